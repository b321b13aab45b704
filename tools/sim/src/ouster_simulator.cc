#include "cairn/sim/ouster_simulator.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "cairn/sim/imu_kinematics.h"

namespace cairn::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr const char* kProfileName = "RNG19_RFL8_SIG16_NIR16";
constexpr double kBeamOriginMm = 27.67;      // OS0 lidar_origin_to_beam_origin_mm
constexpr double kAzimuthPatternDeg[4] = {4.22, 1.41, -1.41, -4.22};
constexpr std::uint32_t kInitId = 5431292;
constexpr const char* kSerial = "992200000128";
constexpr std::uint32_t kRangeMask = 0x7FFFF;  // 19-bit range, mm
constexpr double kAmbientNearIr = 40.0;

void put_u16(std::byte* p, std::uint16_t v) {
  p[0] = static_cast<std::byte>(v & 0xFFU);
  p[1] = static_cast<std::byte>(v >> 8);
}
void put_le(std::byte* p, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::byte>((v >> (8 * i)) & 0xFFU);
}

}  // namespace

int ouster_mode_columns(const std::string& mode) {
  if (mode == "1024x10") return 1024;
  if (mode == "2048x10") return 2048;
  return 0;
}

std::string os0_128_metadata_json(const std::string& mode) {
  const int w = ouster_mode_columns(mode);
  if (w == 0) throw std::invalid_argument("unsupported Ouster mode '" + mode + "' (1024x10 or 2048x10)");
  nlohmann::ordered_json alt = nlohmann::ordered_json::array();
  nlohmann::ordered_json az = nlohmann::ordered_json::array();
  nlohmann::ordered_json shift = nlohmann::ordered_json::array();
  for (int i = 0; i < OusterSimulator::kPixels; ++i) {
    // Rounded to 1e-4 degree so the JSON text is short and exact.
    const double a = std::round((45.0 - 90.0 * i / (OusterSimulator::kPixels - 1)) * 1e4) / 1e4;
    const double z = kAzimuthPatternDeg[i % 4];
    alt.push_back(a);
    az.push_back(z);
    shift.push_back(static_cast<int>(std::lround(z * w / 360.0)));
  }
  nlohmann::ordered_json j;
  j["sensor_info"] = {{"prod_line", "OS-0-128"},
                      {"prod_sn", kSerial},
                      {"build_rev", "v2.5.3"},
                      {"initialization_id", kInitId},
                      {"status", "RUNNING"}};
  j["config_params"] = {{"lidar_mode", mode},
                        {"timestamp_mode", "TIME_FROM_INTERNAL_OSC"},
                        {"udp_port_lidar", 7502},
                        {"udp_port_imu", 7503},
                        {"udp_profile_lidar", kProfileName},
                        {"udp_profile_imu", "LEGACY"},
                        {"columns_per_packet", OusterSimulator::kColumnsPerPacket}};
  j["beam_intrinsics"] = {{"beam_altitude_angles", alt},
                          {"beam_azimuth_angles", az},
                          {"lidar_origin_to_beam_origin_mm", kBeamOriginMm},
                          {"beam_to_lidar_transform",
                           {1, 0, 0, kBeamOriginMm, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}};
  j["lidar_intrinsics"] = {{"lidar_to_sensor_transform", {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1}}};
  j["imu_intrinsics"] = {{"imu_to_sensor_transform", {1, 0, 0, 6.253, 0, 1, 0, -11.775, 0, 0, 1, 7.645, 0, 0, 0, 1}}};
  j["lidar_data_format"] = {{"columns_per_frame", w},
                            {"columns_per_packet", OusterSimulator::kColumnsPerPacket},
                            {"pixels_per_column", OusterSimulator::kPixels},
                            {"column_window", {0, w - 1}},
                            {"pixel_shift_by_row", shift},
                            {"udp_profile_lidar", kProfileName},
                            {"udp_profile_imu", "LEGACY"},
                            {"fps", 10}};
  return j.dump(2) + "\n";
}

void check_ouster_metadata(const drivers::OusterMetadata& md, const std::string& mode) {
  const int w = ouster_mode_columns(mode);
  std::string problem;
  if (w == 0) {
    problem = "unsupported mode '" + mode + "'";
  } else if (md.udp_profile_lidar != drivers::OusterLidarProfile::kRng19Rfl8Sig16Nir16) {
    problem = "udp_profile_lidar is " + md.udp_profile_lidar_name + ", the simulator emits " + kProfileName;
  } else if (md.pixels_per_column != OusterSimulator::kPixels) {
    problem = "pixels_per_column " + std::to_string(md.pixels_per_column) + ", expected 128";
  } else if (md.columns_per_packet != OusterSimulator::kColumnsPerPacket) {
    problem = "columns_per_packet " + std::to_string(md.columns_per_packet) + ", expected 16";
  } else if (md.columns_per_frame != w) {
    problem = "columns_per_frame " + std::to_string(md.columns_per_frame) + " but the scenario's mode is " + mode;
  } else if (md.mode_fps != 10) {
    problem = "fps " + std::to_string(md.mode_fps) + ", expected 10";
  } else if (md.column_window[0] != 0 || md.column_window[1] != w - 1) {
    problem = "column_window is not the full frame";
  }
  if (!problem.empty()) throw std::runtime_error("ouster simulator metadata: " + problem);
}

OusterSimulator::OusterSimulator(const OusterOptions& options, const drivers::OusterMetadata& metadata,
                                 const World& world, const Trajectory& trajectory, MountModel mount,
                                 std::uint16_t data_stream, Time start, double duration_s, std::uint64_t seed)
    : options_(options),
      world_(world),
      trajectory_(trajectory),
      mount_(std::move(mount)),
      stream_(data_stream),
      start_(start),
      end_ns_(Duration::seconds(duration_s).ns()),
      random_(seed, kStreamOuster) {
  check_ouster_metadata(metadata, options.mode);
  width_ = metadata.columns_per_frame;
  frame_ns_ = 1'000'000'000 / metadata.mode_fps;
  packets_per_frame_ = static_cast<std::uint64_t>(width_ / kColumnsPerPacket);
  init_id_ = metadata.initialization_id & 0xFFFFFFU;
  for (char c : metadata.prod_sn) {
    if (c < '0' || c > '9') break;
    serial_ = serial_ * 10 + static_cast<std::uint64_t>(c - '0');
  }
  serial_ &= 0xFFFFFFFFFFULL;
  n_m_ = metadata.beam_to_lidar_transform[3] * 1e-3;
  nz_m_ = metadata.beam_to_lidar_transform[11] * 1e-3;
  d_m_ = std::sqrt(n_m_ * n_m_ + nz_m_ * nz_m_);
  for (int i = 0; i < kPixels; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const double phi = metadata.beam_altitude_angles_deg[u] * kDegToRad;
    const double theta_az = -metadata.beam_azimuth_angles_deg[u] * kDegToRad;
    cos_alt_[u] = std::cos(phi);
    sin_alt_[u] = std::sin(phi);
    cos_az_[u] = std::cos(theta_az);
    sin_az_[u] = std::sin(theta_az);
  }
  const auto& t = metadata.lidar_to_sensor_transform;
  R_sensor_lidar_ << t[0], t[1], t[2], t[4], t[5], t[6], t[8], t[9], t[10];
  t_sensor_lidar_m_ = Eigen::Vector3d(t[3], t[7], t[11]) * 1e-3;
  packet_.assign(kPacketHeaderBytes +
                     static_cast<std::size_t>(kColumnsPerPacket) * (kColumnHeaderBytes + kPixels * kPixelBytes) +
                     kPacketFooterBytes,
                 std::byte{0});
}

std::int64_t OusterSimulator::column_time_ns(std::uint64_t global_column) const {
  const std::uint64_t w = static_cast<std::uint64_t>(width_);
  return static_cast<std::int64_t>(global_column / w) * frame_ns_ +
         column_offset_ns(static_cast<int>(global_column % w));
}

Time OusterSimulator::next_time() const {
  const std::uint64_t first_column = packet_index_ * kColumnsPerPacket;
  if (column_time_ns(first_column) >= end_ns_) return Time::max();
  return start_ + Duration::nanoseconds(column_time_ns(first_column + kColumnsPerPacket));
}

void OusterSimulator::emit_next(const EmitFn& emit) {
  const Time t = next_time();
  if (t == Time::max()) return;
  build_packet(packet_index_);
  emit(t, stream_, packet_);
  ++packet_index_;
}

void OusterSimulator::build_packet(std::uint64_t packet_index) {
  const std::uint64_t frame = packet_index / packets_per_frame_;
  std::byte* p = packet_.data();
  std::memset(p, 0, packet_.size());
  put_u16(p, 1);  // lidar packet
  put_u16(p + 2, static_cast<std::uint16_t>(frame & 0xFFFFU));
  put_le(p + 4, init_id_, 3);
  put_le(p + 7, serial_, 5);
  const double two_pi = 2.0 * std::numbers::pi;
  const bool fog = !world_.fog().empty();
  std::byte* column = p + kPacketHeaderBytes;
  for (int c = 0; c < kColumnsPerPacket; ++c) {
    const std::uint64_t global_column = packet_index * kColumnsPerPacket + static_cast<std::uint64_t>(c);
    const int m = static_cast<int>(global_column % static_cast<std::uint64_t>(width_));
    const std::int64_t t_ns = column_time_ns(global_column);
    put_le(column, static_cast<std::uint64_t>(start_.ns() + t_ns), 8);
    put_u16(column + 8, static_cast<std::uint16_t>(m));
    put_u16(column + 10, 1);  // valid
    const double t_s = static_cast<double>(t_ns) * 1e-9;
    const Rigid3d T_world_sensor = trajectory_.pose(t_s) * mount_.T_base_sensor(t_s);
    const Eigen::Matrix3d R_world_lidar = T_world_sensor.rotation().toRotationMatrix() * R_sensor_lidar_;
    const Eigen::Vector3d t_world_lidar = T_world_sensor * t_sensor_lidar_m_;
    const double theta_enc = two_pi * (1.0 - static_cast<double>(m) / static_cast<double>(width_));
    const double ce = std::cos(theta_enc);
    const double se = std::sin(theta_enc);
    // Beam origin of this column: the same for every row (n along the encoder angle, n_z up).
    const Eigen::Vector3d origin = t_world_lidar + R_world_lidar * Eigen::Vector3d(n_m_ * ce, n_m_ * se, nz_m_);
    std::byte* pixel = column + kColumnHeaderBytes;
    for (int i = 0; i < kPixels; ++i, pixel += kPixelBytes) {
      const auto u = static_cast<std::size_t>(i);
      // cos/sin(θ_enc + θ_az) by the angle-addition formulas.
      const double cs = ce * cos_az_[u] - se * sin_az_[u];
      const double sn = se * cos_az_[u] + ce * sin_az_[u];
      const Eigen::Vector3d dir = R_world_lidar * Eigen::Vector3d(cs * cos_alt_[u], sn * cos_alt_[u], sin_alt_[u]);
      const auto hit = world_.cast(origin, dir, options_.max_range_m);
      const double length = hit ? hit->distance_m : options_.max_range_m;
      bool returned = hit.has_value();
      double distance = 0.0;
      double reflectivity = 0.0;
      double signal = 0.0;
      double transmission = 1.0;
      if (fog) {
        const World::FogPath path = world_.fog_path(origin, dir, length, t_s);
        if (path.optical_depth > 0.0) {
          transmission = std::exp(-2.0 * path.optical_depth);
          if (random_.uniform() >= transmission) {
            returned = false;
            if (random_.uniform() < options_.fog_backscatter) {
              const double span = std::max(1e-3, std::min(path.first_exit_m, length) - path.first_entry_m);
              distance = path.first_entry_m + span * random_.uniform();
              reflectivity = 1.0 + 3.0 * random_.uniform();
              signal = 5.0 + 20.0 * random_.uniform();
            }
          }
        }
      }
      if (returned) {
        const double material = world_.materials()[hit->material].reflectivity;
        const double incidence = std::abs(hit->normal.dot(dir));
        distance = hit->distance_m + random_.gaussian(options_.range_noise_m);
        reflectivity = 100.0 * material;
        const double r = std::max(distance, 0.3);
        signal = 4000.0 * material * incidence * transmission / (r * r) + 5.0;
      }
      std::uint32_t range_mm = 0;
      if (distance > 0.0) {
        const long mm = std::lround((distance + d_m_) * 1000.0);
        range_mm = static_cast<std::uint32_t>(std::clamp(mm, 0L, static_cast<long>(kRangeMask)));
      }
      put_le(pixel, range_mm, 4);
      pixel[4] = static_cast<std::byte>(range_mm == 0 ? 0 : std::clamp(std::lround(reflectivity), 0L, 255L));
      put_u16(pixel + 6, static_cast<std::uint16_t>(range_mm == 0 ? 0 : std::clamp(std::lround(signal), 0L, 65535L)));
      put_u16(pixel + 8, static_cast<std::uint16_t>(kAmbientNearIr));
    }
    column += kColumnHeaderBytes + kPixels * kPixelBytes;
  }
}

OusterImuSimulator::OusterImuSimulator(const drivers::OusterMetadata& metadata, const Trajectory& trajectory,
                                       MountModel mount, std::uint16_t imu_stream, Time start, double duration_s,
                                       std::uint64_t seed)
    : trajectory_(trajectory),
      mount_(std::move(mount)),
      stream_(imu_stream),
      start_(start),
      end_ns_(Duration::seconds(duration_s).ns()),
      random_(seed, kStreamOusterImu) {
  const auto& m = metadata.imu_to_sensor_transform;
  Eigen::Matrix3d R;
  R << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
  T_sensor_imu_ = Rigid3d(Eigen::Vector3d(m[3], m[7], m[11]) * 1e-3, Eigen::Quaterniond(R).normalized());
}

Time OusterImuSimulator::next_time() const {
  const auto t = static_cast<std::int64_t>(index_) * kPeriodNs;
  return t < end_ns_ ? start_ + Duration::nanoseconds(t) : Time::max();
}

void OusterImuSimulator::emit_next(const EmitFn& emit) {
  const auto t_ns = static_cast<std::int64_t>(index_) * kPeriodNs;
  if (t_ns >= end_ns_) return;
  constexpr double kGravity = 9.80665;
  constexpr double kGyroNoiseDegSqrtHz = 0.01;
  constexpr double kAccelNoiseGSqrtHz = 100e-6;
  const double rate_hz = 1e9 / static_cast<double>(kPeriodNs);
  const double t = static_cast<double>(t_ns) * 1e-9;
  const auto imu_pose = [&](double at) { return trajectory_.pose(at) * mount_.T_base_sensor(at) * T_sensor_imu_; };
  const ImuKinematics k = mean_imu_kinematics(imu_pose, t, 1.0 / rate_hz, kGravity);
  const Eigen::Vector3d& omega_rad_s = k.angular_velocity_rad_s;
  const Eigen::Vector3d& specific_force = k.specific_force_m_s2;
  const auto stamp = static_cast<std::uint64_t>(start_.ns() + t_ns);
  std::byte* p = packet_.data();
  put_le(p, stamp, 8);
  put_le(p + 8, stamp, 8);
  put_le(p + 16, stamp, 8);
  for (int i = 0; i < 3; ++i) {
    const auto accel_g = static_cast<float>(specific_force[i] / kGravity +
                                            random_.gaussian(kAccelNoiseGSqrtHz * std::sqrt(rate_hz)));
    const auto gyro_deg_s = static_cast<float>(omega_rad_s[i] / kDegToRad +
                                               random_.gaussian(kGyroNoiseDegSqrtHz * std::sqrt(rate_hz)));
    std::memcpy(p + 24 + 4 * i, &accel_g, 4);  // little-endian host (x86-64, aarch64)
    std::memcpy(p + 36 + 4 * i, &gyro_deg_s, 4);
  }
  emit(start_ + Duration::nanoseconds(t_ns), stream_, packet_);
  ++index_;
}

}  // namespace cairn::sim
