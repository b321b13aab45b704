#include "cairn/drivers/ouster/ouster_metadata.h"

#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <nlohmann/json.hpp>

namespace cairn::drivers {
namespace {

using nlohmann::json;

constexpr std::array<double, 16> kDefaultLidarToSensor = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1};
constexpr std::array<double, 16> kDefaultImuToSensor = {1, 0, 0, 6.253, 0, 1, 0, -11.775, 0, 0, 1, 7.645, 0, 0, 0, 1};

struct ParseError {
  std::string message;
};

// A JSON object together with the key path that led to it, for error messages.
struct Node {
  const json* value = nullptr;
  std::string path;  // "" for the root

  std::string child_path(std::string_view key) const {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
  }
  const json* find(std::string_view key) const {
    if (value == nullptr || !value->is_object()) return nullptr;
    const auto it = value->find(key);
    return it == value->end() ? nullptr : &*it;
  }
  std::optional<Node> object(std::string_view key) const {
    const json* j = find(key);
    if (j == nullptr) return std::nullopt;
    if (!j->is_object()) throw ParseError{child_path(key) + ": expected an object"};
    return Node{j, child_path(key)};
  }
  std::optional<double> number(std::string_view key) const {
    const json* j = find(key);
    if (j == nullptr || j->is_null()) return std::nullopt;
    if (!j->is_number()) throw ParseError{child_path(key) + ": expected a number"};
    return j->get<double>();
  }
  std::optional<std::int64_t> integer(std::string_view key) const {
    const json* j = find(key);
    if (j == nullptr || j->is_null()) return std::nullopt;
    if (j->is_number_integer()) return j->get<std::int64_t>();
    // Some firmware writes integers as strings (initialization_id, prod_sn).
    if (j->is_string()) {
      const std::string s = j->get<std::string>();
      std::int64_t v = 0;
      std::size_t used = 0;
      try {
        v = std::stoll(s, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == s.size() && !s.empty()) return v;
    }
    throw ParseError{child_path(key) + ": expected an integer"};
  }
  std::optional<std::string> text(std::string_view key) const {
    const json* j = find(key);
    if (j == nullptr || j->is_null()) return std::nullopt;
    if (j->is_string()) return j->get<std::string>();
    if (j->is_number_integer()) return std::to_string(j->get<std::int64_t>());
    throw ParseError{child_path(key) + ": expected a string"};
  }
  std::optional<std::vector<double>> numbers(std::string_view key) const {
    const json* j = find(key);
    if (j == nullptr || j->is_null()) return std::nullopt;
    if (!j->is_array()) throw ParseError{child_path(key) + ": expected an array of numbers"};
    std::vector<double> out;
    out.reserve(j->size());
    for (std::size_t i = 0; i < j->size(); ++i) {
      const json& e = (*j)[i];
      if (!e.is_number()) throw ParseError{child_path(key) + "[" + std::to_string(i) + "]: expected a number"};
      out.push_back(e.get<double>());
    }
    return out;
  }
};

// First of several places a key may live (nested object, then flat fallbacks).
template <typename T, typename Getter>
std::optional<T> first_of(std::initializer_list<const Node*> nodes, std::string_view key, Getter get) {
  for (const Node* n : nodes) {
    if (n == nullptr) continue;
    if (auto v = get(*n, key)) return v;
  }
  return std::nullopt;
}

std::string where(std::initializer_list<const Node*> nodes, std::string_view key) {
  for (const Node* n : nodes) {
    if (n != nullptr && n->find(key) != nullptr) return n->child_path(key);
  }
  for (const Node* n : nodes) {
    if (n != nullptr) return n->child_path(key);
  }
  return std::string(key);
}

int checked_int(std::int64_t v, std::int64_t lo, std::int64_t hi, const std::string& path) {
  if (v < lo || v > hi) {
    throw ParseError{path + ": " + std::to_string(v) + " outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]"};
  }
  return static_cast<int>(v);
}

std::array<double, 16> matrix(const std::vector<double>& v, const std::string& path) {
  if (v.size() != 16) throw ParseError{path + ": expected 16 numbers (row-major 4x4), got " + std::to_string(v.size())};
  std::array<double, 16> m{};
  for (std::size_t i = 0; i < 16; ++i) m[i] = v[i];
  return m;
}

// "1024x10" → (1024, 10).
std::optional<std::pair<int, int>> parse_mode(const std::string& mode) {
  const auto x = mode.find('x');
  if (x == std::string::npos || x == 0 || x + 1 >= mode.size()) return std::nullopt;
  try {
    std::size_t used_w = 0;
    std::size_t used_f = 0;
    const int w = std::stoi(mode.substr(0, x), &used_w);
    const int f = std::stoi(mode.substr(x + 1), &used_f);
    if (used_w != x || used_f != mode.size() - x - 1 || w <= 0 || f <= 0) return std::nullopt;
    return std::make_pair(w, f);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

OusterMetadata parse(const json& root_json) {
  if (!root_json.is_object()) throw ParseError{"(root): expected a JSON object"};
  const Node root{&root_json, ""};
  OusterMetadata md;

  const auto sensor_info = root.object("sensor_info");
  const auto beam = root.object("beam_intrinsics");
  const auto lidar_intr = root.object("lidar_intrinsics");
  const auto imu_intr = root.object("imu_intrinsics");
  const auto config = root.object("config_params");
  auto format = root.object("lidar_data_format");
  md.nested_layout = sensor_info || beam || lidar_intr || imu_intr || config;
  if (!format) format = root.object("data_format");

  const Node* si = sensor_info ? &*sensor_info : nullptr;
  const Node* bi = beam ? &*beam : nullptr;
  const Node* li = lidar_intr ? &*lidar_intr : nullptr;
  const Node* ii = imu_intr ? &*imu_intr : nullptr;
  const Node* cp = config ? &*config : nullptr;
  const Node* df = format ? &*format : nullptr;
  const Node* top = &root;

  const auto num = [](const Node& n, std::string_view k) { return n.number(k); };
  const auto integer = [](const Node& n, std::string_view k) { return n.integer(k); };
  const auto text = [](const Node& n, std::string_view k) { return n.text(k); };
  const auto numbers = [](const Node& n, std::string_view k) { return n.numbers(k); };

  md.prod_line = first_of<std::string>({si, top}, "prod_line", text).value_or("");
  md.prod_sn = first_of<std::string>({si, top}, "prod_sn", text).value_or("");
  md.build_rev = first_of<std::string>({si, top}, "build_rev", text).value_or("");
  if (auto v = first_of<std::int64_t>({si, top}, "initialization_id", integer)) {
    md.initialization_id = static_cast<std::uint32_t>(checked_int(*v, 0, 0xFFFFFF, where({si, top}, "initialization_id")));
  }

  md.lidar_mode = first_of<std::string>({cp, top}, "lidar_mode", text).value_or("");
  const auto mode = parse_mode(md.lidar_mode);
  if (!md.lidar_mode.empty() && !mode) {
    throw ParseError{where({cp, top}, "lidar_mode") + ": expected \"<columns>x<fps>\", got \"" + md.lidar_mode + "\""};
  }
  if (mode) md.mode_fps = mode->second;
  if (auto fps = first_of<std::int64_t>({df}, "fps", integer)) md.mode_fps = checked_int(*fps, 1, 1000, where({df}, "fps"));
  md.timestamp_mode = first_of<std::string>({cp, top}, "timestamp_mode", text).value_or("");
  if (auto v = first_of<std::int64_t>({cp, top}, "udp_port_lidar", integer)) {
    md.udp_port_lidar = static_cast<std::uint16_t>(checked_int(*v, 0, 65535, where({cp, top}, "udp_port_lidar")));
  }
  if (auto v = first_of<std::int64_t>({cp, top}, "udp_port_imu", integer)) {
    md.udp_port_imu = static_cast<std::uint16_t>(checked_int(*v, 0, 65535, where({cp, top}, "udp_port_imu")));
  }
  if (auto v = first_of<std::string>({df, cp, top}, "udp_profile_lidar", text)) md.udp_profile_lidar_name = *v;
  md.udp_profile_lidar = ouster_lidar_profile_from_name(md.udp_profile_lidar_name);
  if (auto v = first_of<std::string>({df, cp, top}, "udp_profile_imu", text)) md.udp_profile_imu_name = *v;
  md.udp_profile_imu = ouster_imu_profile_from_name(md.udp_profile_imu_name);

  // Beam intrinsics.
  const std::string alt_path = where({bi, top}, "beam_altitude_angles");
  const std::string az_path = where({bi, top}, "beam_azimuth_angles");
  auto alt = first_of<std::vector<double>>({bi, top}, "beam_altitude_angles", numbers);
  auto az = first_of<std::vector<double>>({bi, top}, "beam_azimuth_angles", numbers);
  if (!alt) throw ParseError{alt_path + ": missing"};
  if (!az) throw ParseError{az_path + ": missing"};
  md.beam_altitude_angles_deg = std::move(*alt);
  md.beam_azimuth_angles_deg = std::move(*az);

  // Data format.
  const int mode_w = mode ? mode->first : 0;
  if (auto v = first_of<std::int64_t>({df}, "columns_per_frame", integer)) {
    md.columns_per_frame = checked_int(*v, 1, 8192, where({df}, "columns_per_frame"));
  } else if (mode_w > 0 && mode_w <= 8192) {
    md.columns_per_frame = mode_w;
  } else {
    throw ParseError{where({df, top}, "columns_per_frame") + ": missing (and no lidar_mode to derive it from)"};
  }
  if (auto v = first_of<std::int64_t>({df, cp}, "columns_per_packet", integer)) {
    md.columns_per_packet = checked_int(*v, 1, 256, where({df, cp}, "columns_per_packet"));
  }
  if (auto v = first_of<std::int64_t>({df}, "pixels_per_column", integer)) {
    md.pixels_per_column = checked_int(*v, 1, 512, where({df}, "pixels_per_column"));
  } else {
    md.pixels_per_column = static_cast<int>(md.beam_altitude_angles_deg.size());
    if (md.pixels_per_column < 1 || md.pixels_per_column > 512) {
      throw ParseError{alt_path + ": expected 1..512 beams, got " + std::to_string(md.pixels_per_column)};
    }
  }
  const auto h = static_cast<std::size_t>(md.pixels_per_column);
  if (md.beam_altitude_angles_deg.size() != h) {
    throw ParseError{alt_path + ": expected " + std::to_string(h) + " entries (pixels_per_column), got " +
                     std::to_string(md.beam_altitude_angles_deg.size())};
  }
  if (md.beam_azimuth_angles_deg.size() != h) {
    throw ParseError{az_path + ": expected " + std::to_string(h) + " entries (pixels_per_column), got " +
                     std::to_string(md.beam_azimuth_angles_deg.size())};
  }
  if (md.columns_per_frame % md.columns_per_packet != 0) {
    throw ParseError{where({df}, "columns_per_frame") + ": " + std::to_string(md.columns_per_frame) +
                     " is not a multiple of columns_per_packet " + std::to_string(md.columns_per_packet)};
  }
  md.column_window = {0, md.columns_per_frame - 1};
  if (auto v = first_of<std::vector<double>>({df}, "column_window", numbers)) {
    const std::string path = where({df}, "column_window");
    if (v->size() != 2) throw ParseError{path + ": expected 2 numbers"};
    for (std::size_t i = 0; i < 2; ++i) {
      const double c = (*v)[i];
      if (c != std::floor(c) || c < 0 || c >= md.columns_per_frame) {
        throw ParseError{path + "[" + std::to_string(i) + "]: expected an integer in [0, columns_per_frame)"};
      }
      md.column_window[i] = static_cast<int>(c);
    }
  }
  if (auto v = first_of<std::vector<double>>({df}, "pixel_shift_by_row", numbers)) {
    const std::string path = where({df}, "pixel_shift_by_row");
    if (v->size() != h) {
      throw ParseError{path + ": expected " + std::to_string(h) + " entries, got " + std::to_string(v->size())};
    }
    for (std::size_t i = 0; i < h; ++i) {
      const double s = (*v)[i];
      if (s != std::floor(s) || std::abs(s) > md.columns_per_frame) {
        throw ParseError{path + "[" + std::to_string(i) + "]: expected an integer with |shift| <= columns_per_frame"};
      }
      md.pixel_shift_by_row.push_back(static_cast<int>(s));
    }
  } else {
    for (std::size_t i = 0; i < h; ++i) {
      md.pixel_shift_by_row.push_back(
          static_cast<int>(std::lround(md.beam_azimuth_angles_deg[i] * md.columns_per_frame / 360.0)));
    }
  }

  // Transforms.
  if (auto v = first_of<double>({bi, top}, "lidar_origin_to_beam_origin_mm", num)) md.lidar_origin_to_beam_origin_mm = *v;
  if (auto v = first_of<std::vector<double>>({bi, top}, "beam_to_lidar_transform", numbers)) {
    md.beam_to_lidar_transform = matrix(*v, where({bi, top}, "beam_to_lidar_transform"));
  } else {
    md.beam_to_lidar_transform = {1, 0, 0, md.lidar_origin_to_beam_origin_mm, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  }
  md.lidar_to_sensor_transform = kDefaultLidarToSensor;
  if (auto v = first_of<std::vector<double>>({li, top}, "lidar_to_sensor_transform", numbers)) {
    md.lidar_to_sensor_transform = matrix(*v, where({li, top}, "lidar_to_sensor_transform"));
  }
  md.imu_to_sensor_transform = kDefaultImuToSensor;
  if (auto v = first_of<std::vector<double>>({ii, top}, "imu_to_sensor_transform", numbers)) {
    md.imu_to_sensor_transform = matrix(*v, where({ii, top}, "imu_to_sensor_transform"));
  }
  return md;
}

}  // namespace

OusterLidarProfile ouster_lidar_profile_from_name(std::string_view name) {
  if (name == "LEGACY") return OusterLidarProfile::kLegacy;
  if (name == "RNG19_RFL8_SIG16_NIR16") return OusterLidarProfile::kRng19Rfl8Sig16Nir16;
  if (name == "RNG19_RFL8_SIG16_NIR16_DUAL") return OusterLidarProfile::kRng19Rfl8Sig16Nir16Dual;
  if (name == "RNG15_RFL8_NIR8") return OusterLidarProfile::kRng15Rfl8Nir8;
  if (name == "FIVE_WORD_PIXEL") return OusterLidarProfile::kFiveWordPixel;
  if (name == "FUSA_RNG15_RFL8_NIR8_DUAL") return OusterLidarProfile::kFusaRng15Rfl8Nir8Dual;
  return OusterLidarProfile::kUnknown;
}

const char* to_string(OusterLidarProfile profile) {
  switch (profile) {
    case OusterLidarProfile::kLegacy: return "LEGACY";
    case OusterLidarProfile::kRng19Rfl8Sig16Nir16: return "RNG19_RFL8_SIG16_NIR16";
    case OusterLidarProfile::kRng19Rfl8Sig16Nir16Dual: return "RNG19_RFL8_SIG16_NIR16_DUAL";
    case OusterLidarProfile::kRng15Rfl8Nir8: return "RNG15_RFL8_NIR8";
    case OusterLidarProfile::kFiveWordPixel: return "FIVE_WORD_PIXEL";
    case OusterLidarProfile::kFusaRng15Rfl8Nir8Dual: return "FUSA_RNG15_RFL8_NIR8_DUAL";
    case OusterLidarProfile::kUnknown: break;
  }
  return "UNKNOWN";
}

OusterImuProfile ouster_imu_profile_from_name(std::string_view name) {
  if (name == "LEGACY") return OusterImuProfile::kLegacy;
  if (name == "ACCEL32_GYRO32_NMEA") return OusterImuProfile::kAccel32Gyro32Nmea;
  return OusterImuProfile::kUnknown;
}

Result<OusterMetadata> parse_ouster_metadata(std::string_view json_text) {
  const json root = json::parse(json_text.begin(), json_text.end(), nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded()) return Error{"ouster metadata: not valid JSON"};
  try {
    return parse(root);
  } catch (const ParseError& e) {
    return Error{"ouster metadata: " + e.message};
  } catch (const json::exception& e) {
    return Error{std::string("ouster metadata: ") + e.what()};
  }
}

OusterMetadata load_ouster_metadata(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open Ouster metadata");
  std::ostringstream ss;
  ss << in.rdbuf();
  auto md = parse_ouster_metadata(ss.str());
  if (!md) throw std::runtime_error(path.string() + ": " + md.error().message);
  return std::move(*md);
}

}  // namespace cairn::drivers
