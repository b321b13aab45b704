#include "cairn/sim/xsens_simulator.h"

#include <bit>
#include <cmath>
#include <numbers>

#include <Eigen/Geometry>

#include "cairn/drivers/xsens/xsens_xbus_frame.h"
#include "cairn/sim/imu_kinematics.h"

namespace cairn::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kGravity = 9.80665;
constexpr double kBiasSettleS = 100.0;

void put_u8(std::vector<std::byte>& out, std::uint8_t v) { out.push_back(static_cast<std::byte>(v)); }
void put_u16be(std::vector<std::byte>& out, std::uint16_t v) {
  put_u8(out, static_cast<std::uint8_t>(v >> 8));
  put_u8(out, static_cast<std::uint8_t>(v & 0xFF));
}
void put_u32be(std::vector<std::byte>& out, std::uint32_t v) {
  put_u16be(out, static_cast<std::uint16_t>(v >> 16));
  put_u16be(out, static_cast<std::uint16_t>(v & 0xFFFF));
}
void put_f32be(std::vector<std::byte>& out, double v) { put_u32be(out, std::bit_cast<std::uint32_t>(static_cast<float>(v))); }
void put_header(std::vector<std::byte>& out, std::uint16_t xdi, std::uint8_t size) {
  put_u16be(out, xdi);
  put_u8(out, size);
}

}  // namespace

void encode_mtdata2_payload(const MtData2Content& c, std::vector<std::byte>& out) {
  put_header(out, 0x1020, 2);
  put_u16be(out, c.packet_counter);
  put_header(out, 0x1060, 4);
  put_u32be(out, c.sample_time_fine);
  put_header(out, 0x2010, 16);  // float32, ENU
  put_f32be(out, c.orientation.w());
  put_f32be(out, c.orientation.x());
  put_f32be(out, c.orientation.y());
  put_f32be(out, c.orientation.z());
  put_header(out, 0x4020, 12);
  for (int i = 0; i < 3; ++i) put_f32be(out, c.acceleration_m_s2[i]);
  put_header(out, 0x8020, 12);
  for (int i = 0; i < 3; ++i) put_f32be(out, c.rate_of_turn_rad_s[i]);
  put_header(out, 0xE020, 4);
  put_u32be(out, c.status_word);
}

XsensSimulator::XsensSimulator(const ImuOptions& options, const Trajectory& trajectory, const Rigid3d& T_base_imu,
                               std::uint16_t stream, std::uint32_t baud_rate, Time start, double duration_s,
                               std::uint64_t seed)
    : options_(options),
      trajectory_(trajectory),
      T_base_imu_(T_base_imu),
      stream_(stream),
      baud_rate_(baud_rate == 0 ? 921600 : baud_rate),
      start_(start),
      end_ns_(Duration::seconds(duration_s).ns()),
      random_(seed, kStreamImu),
      ticks_per_sample_(std::llround(10000.0 / options.rate_hz)) {
  const double gyro_bias = options_.gyro_bias_stability_deg_h * kDegToRad / 3600.0;
  const double accel_bias = options_.accel_bias_stability_mg * 1e-3 * kGravity;
  for (int i = 0; i < 3; ++i) {
    gyro_bias_[i] = random_.gaussian(gyro_bias);
    accel_bias_[i] = random_.gaussian(accel_bias);
  }
  payload_.reserve(96);
  frame_.resize(drivers::kXbusMaxFrameBytes);
}

std::int64_t XsensSimulator::sample_ns(std::uint64_t k) const {
  return static_cast<std::int64_t>(k) * ticks_per_sample_ * 100000;  // 10 kHz ticks
}

std::int64_t XsensSimulator::transfer_ns() const {
  // 10 bits per byte (start, 8 data, stop) of a 75-byte frame plus ~0.5 ms of USB-serial latency.
  return static_cast<std::int64_t>(75.0 * 10.0 / baud_rate_ * 1e9) + 500000;
}

Time XsensSimulator::next_time() const {
  const std::int64_t t = sample_ns(index_);
  return t < end_ns_ ? start_ + Duration::nanoseconds(t + transfer_ns()) : Time::max();
}

void XsensSimulator::emit_next(const EmitFn& emit) {
  const std::int64_t t_ns = sample_ns(index_);
  if (t_ns >= end_ns_) return;
  const double t = static_cast<double>(t_ns) * 1e-9;
  const double dt = 1.0 / options_.rate_hz;
  const auto imu_pose = [this](double at) { return trajectory_.pose(at) * T_base_imu_; };
  const ImuKinematics k = mean_imu_kinematics(imu_pose, t, dt, kGravity);
  const Rigid3d now = imu_pose(t);
  const Eigen::Vector3d& omega = k.angular_velocity_rad_s;
  const Eigen::Vector3d& specific_force = k.specific_force_m_s2;

  const double gyro_sigma = options_.gyro_noise_deg_s_sqrt_hz * kDegToRad * std::sqrt(options_.rate_hz);
  const double accel_sigma = options_.accel_noise_ug_sqrt_hz * 1e-6 * kGravity * std::sqrt(options_.rate_hz);
  const double gyro_walk = options_.gyro_bias_stability_deg_h * kDegToRad / 3600.0 * std::sqrt(dt / kBiasSettleS);
  const double accel_walk = options_.accel_bias_stability_mg * 1e-3 * kGravity * std::sqrt(dt / kBiasSettleS);
  MtData2Content c;
  c.packet_counter = static_cast<std::uint16_t>(index_ & 0xFFFF);
  c.sample_time_fine =
      static_cast<std::uint32_t>((kFirstSampleTimeFine + index_ * static_cast<std::uint64_t>(ticks_per_sample_)) &
                                 0xFFFFFFFFULL);
  for (int i = 0; i < 3; ++i) {
    c.rate_of_turn_rad_s[i] = omega[i] + gyro_bias_[i] + random_.gaussian(gyro_sigma);
    c.acceleration_m_s2[i] = specific_force[i] + accel_bias_[i] + random_.gaussian(accel_sigma);
    gyro_bias_[i] += random_.gaussian(gyro_walk);
    accel_bias_[i] += random_.gaussian(accel_walk);
  }
  // Fused orientation: truth with ~0.2° roll/pitch and ~0.5° heading error.
  const Eigen::Vector3d err(random_.gaussian(0.2 * kDegToRad), random_.gaussian(0.2 * kDegToRad),
                            random_.gaussian(0.5 * kDegToRad));
  c.orientation = (Eigen::Quaterniond(Eigen::AngleAxisd(err.norm(), err.norm() > 0 ? Eigen::Vector3d(err.normalized())
                                                                                     : Eigen::Vector3d::UnitZ())) *
                   now.rotation())
                      .normalized();
  payload_.clear();
  encode_mtdata2_payload(c, payload_);
  const std::size_t n = drivers::encode_xbus_frame(drivers::xbus_mid::kMtData2, payload_, frame_);
  emit(start_ + Duration::nanoseconds(t_ns + transfer_ns()), stream_, std::span<const std::byte>(frame_.data(), n));
  ++index_;
}

}  // namespace cairn::sim
