#include "cairn/drivers/velodyne/velodyne_calibration.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace cairn::drivers {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct AngleRow {
  double elevation_deg;
  double azimuth_offset_deg;
  double vertical_offset_mm;
};

// protocols.md §1.4 (vertical offsets = 41.91 mm × tan(−ω)).
constexpr std::array<AngleRow, 16> kVlp16 = {{
    {-15, 0, 11.23}, {1, 0, -0.73}, {-13, 0, 9.68}, {3, 0, -2.20}, {-11, 0, 8.15}, {5, 0, -3.67},
    {-9, 0, 6.64},   {7, 0, -5.15}, {-7, 0, 5.15},  {9, 0, -6.64}, {-5, 0, 3.67},  {11, 0, -8.15},
    {-3, 0, 2.20},   {13, 0, -9.68}, {-1, 0, 0.73}, {15, 0, -11.23},
}};

// protocols.md §1.4: −10° … +10° in 4/3° steps, interleaved like the VLP-16.
constexpr std::array<AngleRow, 16> kPuckHiRes = {{
    {-10.0, 0, 7.4},          {2.0 / 3.0, 0, -0.9},  {-26.0 / 3.0, 0, 6.5}, {2.0, 0, -1.8},
    {-22.0 / 3.0, 0, 5.5},    {10.0 / 3.0, 0, -2.7}, {-6.0, 0, 4.6},        {14.0 / 3.0, 0, -3.7},
    {-14.0 / 3.0, 0, 3.7},    {6.0, 0, -4.6},        {-10.0 / 3.0, 0, 2.7}, {22.0 / 3.0, 0, -5.5},
    {-2.0, 0, 1.8},           {26.0 / 3.0, 0, -6.5}, {-2.0 / 3.0, 0, 0.9},  {10.0, 0, -7.4},
}};

// nebula calibration/VLP32.yaml (vert_correction, rot_correction), converted to degrees.
constexpr std::array<AngleRow, 32> kVlp32c = {{
    {-25.0, -1.4, 0},  {-1.0, 4.2, 0},    {-1.667, -1.4, 0}, {-15.639, 1.4, 0}, {-11.31, -1.4, 0},
    {0.0, 1.4, 0},     {-0.667, -4.2, 0}, {-8.843, 1.4, 0},  {-7.254, -1.4, 0}, {0.333, 4.2, 0},
    {-0.333, -1.4, 0}, {-6.148, 1.4, 0},  {-5.333, -4.2, 0}, {1.333, 1.4, 0},   {0.667, -4.2, 0},
    {-4.0, 1.4, 0},    {-4.667, -1.4, 0}, {1.667, 4.2, 0},   {1.0, -1.4, 0},    {-3.667, 4.2, 0},
    {-3.333, -4.2, 0}, {3.333, 1.4, 0},   {2.333, -1.4, 0},  {-2.667, 1.4, 0},  {-3.0, -1.4, 0},
    {7.0, 1.4, 0},     {4.667, -1.4, 0},  {-2.333, 4.2, 0},  {-2.0, -4.2, 0},   {15.0, 1.4, 0},
    {10.333, -1.4, 0}, {-1.333, 1.4, 0},
}};

// nebula calibration/HDL32.yaml: −30.67° … +10.67°, interleaved.
constexpr std::array<AngleRow, 32> kHdl32e = {{
    {-30.67, 0, 0}, {-9.33, 0, 0},  {-29.33, 0, 0}, {-8.0, 0, 0},   {-28.0, 0, 0},  {-6.67, 0, 0},
    {-26.67, 0, 0}, {-5.33, 0, 0},  {-25.33, 0, 0}, {-4.0, 0, 0},   {-24.0, 0, 0},  {-2.67, 0, 0},
    {-22.67, 0, 0}, {-1.33, 0, 0},  {-21.33, 0, 0}, {0.0, 0, 0},    {-20.0, 0, 0},  {1.33, 0, 0},
    {-18.67, 0, 0}, {2.67, 0, 0},   {-17.33, 0, 0}, {4.0, 0, 0},    {-16.0, 0, 0},  {5.33, 0, 0},
    {-14.67, 0, 0}, {6.67, 0, 0},   {-13.33, 0, 0}, {8.0, 0, 0},    {-12.0, 0, 0},  {9.33, 0, 0},
    {-10.67, 0, 0}, {10.67, 0, 0},
}};

int expected_lasers(VelodyneModel model) {
  return (model == VelodyneModel::kVlp16 || model == VelodyneModel::kPuckHiRes) ? 16 : 32;
}

void assign_rings(std::vector<VelodyneLaserCorrection>& lasers) {
  std::vector<std::size_t> order(lasers.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return lasers[a].elevation_deg < lasers[b].elevation_deg;
  });
  for (std::size_t r = 0; r < order.size(); ++r) lasers[order[r]].ring = static_cast<std::uint16_t>(r);
}

template <std::size_t N>
std::vector<VelodyneLaserCorrection> from_rows(const std::array<AngleRow, N>& rows) {
  std::vector<VelodyneLaserCorrection> lasers;
  lasers.reserve(N);
  for (const AngleRow& row : rows) {
    VelodyneLaserCorrection c;
    c.elevation_deg = row.elevation_deg;
    c.azimuth_offset_deg = row.azimuth_offset_deg;
    c.vertical_offset_m = row.vertical_offset_mm * 1e-3;
    lasers.push_back(c);
  }
  assign_rings(lasers);
  return lasers;
}

std::string lower_alnum(const std::string& s) {
  std::string out;
  for (char ch : s) {
    if (std::isalnum(static_cast<unsigned char>(ch)) != 0) out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(ch))));
  }
  return out;
}

}  // namespace

const char* to_string(VelodyneModel model) {
  switch (model) {
    case VelodyneModel::kVlp16: return "VLP-16";
    case VelodyneModel::kPuckHiRes: return "Puck Hi-Res";
    case VelodyneModel::kVlp32c: return "VLP-32C";
    case VelodyneModel::kHdl32e: return "HDL-32E";
  }
  return "unknown";
}

VelodyneModel velodyne_model_from_string(const std::string& name) {
  const std::string n = lower_alnum(name);
  if (n == "vlp16" || n == "pucklite") return VelodyneModel::kVlp16;
  if (n == "puckhires" || n == "vlp16hires") return VelodyneModel::kPuckHiRes;
  if (n == "vlp32c" || n == "vlp32") return VelodyneModel::kVlp32c;
  if (n == "hdl32e" || n == "hdl32") return VelodyneModel::kHdl32e;
  throw std::invalid_argument("unknown Velodyne model '" + name +
                              "', expected one of VLP16, PuckHiRes, VLP32C, HDL32E");
}

VelodyneCalibration VelodyneCalibration::builtin(VelodyneModel model) {
  VelodyneCalibration cal;
  cal.model = model;
  switch (model) {
    case VelodyneModel::kVlp16: cal.lasers = from_rows(kVlp16); break;
    case VelodyneModel::kPuckHiRes: cal.lasers = from_rows(kPuckHiRes); break;
    case VelodyneModel::kVlp32c:
      cal.lasers = from_rows(kVlp32c);
      cal.distance_resolution_m = 0.004;
      break;
    case VelodyneModel::kHdl32e: cal.lasers = from_rows(kHdl32e); break;
  }
  return cal;
}

VelodyneFiringTiming VelodyneCalibration::timing() const {
  VelodyneFiringTiming t;
  switch (model) {
    case VelodyneModel::kVlp16:
    case VelodyneModel::kPuckHiRes:
      break;  // defaults: 2 × 16 lasers, 2.304 µs steps, 55.296 µs sequences
    case VelodyneModel::kVlp32c:
      t.lasers = 32;
      t.sequences_per_block = 1;
      t.block_period_ns = 55296;
      t.sequence_period_ns = 55296;
      t.slot_step_ns = 2304;
      t.lasers_per_firing_group = 2;
      break;
    case VelodyneModel::kHdl32e:
      t.lasers = 32;
      t.sequences_per_block = 1;
      t.block_period_ns = 46080;
      t.sequence_period_ns = 46080;
      t.slot_step_ns = 1152;
      break;
  }
  return t;
}

VelodyneCalibration load_velodyne_calibration_yaml(const std::string& path, VelodyneModel model) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                             ": cannot parse Velodyne calibration: " + e.msg);
  }
  const YAML::Node lasers = root["lasers"];
  if (!lasers || !lasers.IsSequence()) throw std::runtime_error(path + ": expected a 'lasers:' list");
  const int n = expected_lasers(model);
  if (static_cast<int>(lasers.size()) != n) {
    throw std::runtime_error(path + ": " + std::to_string(lasers.size()) + " lasers, " + to_string(model) + " has " +
                             std::to_string(n));
  }
  VelodyneCalibration cal = VelodyneCalibration::builtin(model);
  std::vector<bool> seen(static_cast<std::size_t>(n), false);
  for (const YAML::Node& laser : lasers) {
    const YAML::Node id_node = laser["laser_id"];
    if (!id_node) {
      throw std::runtime_error(path + ":" + std::to_string(laser.Mark().line + 1) + ": laser entry without laser_id");
    }
    const int id = id_node.as<int>();
    if (id < 0 || id >= n || seen[static_cast<std::size_t>(id)]) {
      throw std::runtime_error(path + ":" + std::to_string(laser.Mark().line + 1) + ": bad or duplicate laser_id " +
                               std::to_string(id));
    }
    seen[static_cast<std::size_t>(id)] = true;
    auto get = [&](const char* key) { return laser[key] ? laser[key].as<double>() : 0.0; };
    VelodyneLaserCorrection& c = cal.lasers[static_cast<std::size_t>(id)];
    c.elevation_deg = get("vert_correction") * kRadToDeg;
    c.azimuth_offset_deg = get("rot_correction") * kRadToDeg;
    c.vertical_offset_m = get("vert_offset_correction");
    c.horizontal_offset_m = get("horiz_offset_correction");
    c.distance_offset_m = get("dist_correction");
  }
  if (root["distance_resolution"]) cal.distance_resolution_m = root["distance_resolution"].as<double>();
  if (!(cal.distance_resolution_m > 0.0) || cal.distance_resolution_m > 0.1) {
    throw std::runtime_error(path + ": distance_resolution must be in (0, 0.1] m");
  }
  assign_rings(cal.lasers);
  return cal;
}

}  // namespace cairn::drivers
