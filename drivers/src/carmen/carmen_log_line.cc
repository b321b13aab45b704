#include "cairn/drivers/carmen/carmen_log_line.h"

#include <charconv>
#include <cmath>
#include <numbers>
#include <string>
#include <system_error>
#include <vector>

namespace cairn::drivers {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_space(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i])) ++i;
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

// Cursor over the tokens of one message; every read reports which field failed.
class Fields {
 public:
  Fields(const std::vector<std::string_view>& tokens, std::string_view message, std::size_t line_number)
      : tokens_(tokens), message_(message), line_number_(line_number) {}

  Error error(const std::string& what) const {
    return Error{"line " + std::to_string(line_number_) + ": " + std::string(message_) + ": " + what};
  }
  std::size_t remaining() const { return tokens_.size() - next_; }

  bool number(double& out, const char* field, Error& err) {
    if (next_ >= tokens_.size()) {
      err = error(std::string("missing ") + field + " (field " + std::to_string(next_) + ")");
      return false;
    }
    std::string_view t = tokens_[next_];
    if (!t.empty() && t.front() == '+') t.remove_prefix(1);
    const char* end = t.data() + t.size();
    const auto [ptr, ec] = std::from_chars(t.data(), end, out);
    if (ec != std::errc() || ptr != end) {
      err = error(std::string("field ") + std::to_string(next_) + " (" + field + ") is not a number: '" +
                  std::string(tokens_[next_]) + "'");
      return false;
    }
    ++next_;
    return true;
  }
  bool finite(double& out, const char* field, Error& err) {
    const std::size_t index = next_;
    if (!number(out, field, err)) return false;
    if (!std::isfinite(out)) {
      err = error(std::string("field ") + std::to_string(index) + " (" + field + ") is not finite");
      return false;
    }
    return true;
  }
  bool count(std::size_t& out, const char* field, std::size_t max, Error& err) {
    const std::size_t index = next_;
    double v = 0.0;
    if (!number(v, field, err)) return false;
    if (!(v >= 0.0) || v != std::floor(v) || v > static_cast<double>(max)) {
      err = error(std::string("field ") + std::to_string(index) + " (" + field + ") must be a count 0.." +
                  std::to_string(max) + ", got '" + std::string(tokens_[index]) + "'");
      return false;
    }
    out = static_cast<std::size_t>(v);
    return true;
  }
  bool text(std::string& out, const char* field, Error& err) {
    if (next_ >= tokens_.size()) {
      err = error(std::string("missing ") + field + " (field " + std::to_string(next_) + ")");
      return false;
    }
    out = std::string(tokens_[next_++]);
    return true;
  }
  bool skip(std::size_t n, const char* field, Error& err) {
    if (remaining() < n) {
      err = error(std::string("missing ") + field);
      return false;
    }
    next_ += n;
    return true;
  }
  bool at_end(Error& err) const {
    if (next_ == tokens_.size()) return true;
    err = error(std::to_string(tokens_.size() - next_) + " unexpected trailing field(s) from field " +
                std::to_string(next_) + " ('" + std::string(tokens_[next_]) + "')");
    return false;
  }

 private:
  const std::vector<std::string_view>& tokens_;
  std::string_view message_;
  std::size_t line_number_;
  std::size_t next_ = 1;
};

// Timestamps must fit Time (int64 ns): |t| < ~292 years.
constexpr double kMaxTimestampS = 9.0e9;

bool timestamps(Fields& f, double& ipc, std::string& host, double& logger, Time& stamp, Error& err) {
  if (!f.finite(ipc, "ipc_timestamp", err) || !f.text(host, "ipc_hostname", err) ||
      !f.finite(logger, "logger_timestamp", err)) {
    return false;
  }
  if (std::fabs(ipc) > kMaxTimestampS || std::fabs(logger) > kMaxTimestampS) {
    err = f.error("timestamp out of range");
    return false;
  }
  stamp = Time::from_seconds(ipc);
  return true;
}

constexpr std::size_t kMaxBeams = 100000;

bool ranges(Fields& f, std::size_t n, std::vector<float>& out, Error& err) {
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    double r = 0.0;
    if (!f.number(r, "range", err)) return false;
    out[i] = static_cast<float>(r);  // NaN/inf kept: LaserScan2d::is_valid() rejects them
  }
  return true;
}

bool pose(Fields& f, Rigid2d& out, const char* field, Error& err) {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  if (!f.finite(x, field, err) || !f.finite(y, field, err) || !f.finite(theta, field, err)) return false;
  out = Rigid2d({x, y}, theta);
  return true;
}

Result<CarmenLine> parse_flaser(Fields& f, std::size_t line_number, const CarmenParseOptions& options) {
  CarmenLine line;
  line.kind = CarmenLineKind::kLaser;
  CarmenLaser& laser = line.laser;
  laser.format = CarmenLaserFormat::kFlaser;
  laser.line_number = line_number;
  Error err;
  std::size_t n = 0;
  if (!f.count(n, "num_readings", kMaxBeams, err)) return err;
  if (f.remaining() != n + 9) {
    return f.error("expected " + std::to_string(n) + " ranges + 6 pose fields + 3 timestamp fields after the beam count, got " +
                   std::to_string(f.remaining()) + " fields");
  }
  if (!ranges(f, n, laser.scan.ranges_m, err) || !pose(f, laser.laser_pose, "laser pose", err) ||
      !pose(f, laser.robot_pose, "odometry pose", err) ||
      !timestamps(f, laser.ipc_timestamp_s, laser.host, laser.logger_timestamp_s, laser.scan.stamp, err) ||
      !f.at_end(err)) {
    return err;
  }
  flaser_beam_geometry(n, laser.scan.angle_min_rad, laser.scan.angle_increment_rad);
  laser.scan.range_min_m = options.range_min_m;
  laser.scan.range_max_m = options.flaser_range_max_m;
  return line;
}

Result<CarmenLine> parse_robotlaser1(Fields& f, std::size_t line_number, const CarmenParseOptions& options) {
  CarmenLine line;
  line.kind = CarmenLineKind::kLaser;
  CarmenLaser& laser = line.laser;
  laser.format = CarmenLaserFormat::kRobotLaser1;
  laser.line_number = line_number;
  Error err;
  double laser_type = 0.0;
  double start_angle = 0.0;
  double fov = 0.0;
  double resolution = 0.0;
  double max_range = 0.0;
  double accuracy = 0.0;
  double remission_mode = 0.0;
  std::size_t n = 0;
  std::size_t m = 0;
  if (!f.finite(laser_type, "laser_type", err) || !f.finite(start_angle, "start_angle", err) ||
      !f.finite(fov, "field_of_view", err) || !f.finite(resolution, "angular_resolution", err) ||
      !f.finite(max_range, "maximum_range", err) || !f.finite(accuracy, "accuracy", err) ||
      !f.finite(remission_mode, "remission_mode", err) || !f.count(n, "num_readings", kMaxBeams, err) ||
      !ranges(f, n, laser.scan.ranges_m, err) || !f.count(m, "num_remissions", kMaxBeams, err) ||
      !f.skip(m, "remission values", err)) {
    return err;
  }
  if (f.remaining() != 6 + 5 + 3) {
    return f.error("expected 6 pose fields + 5 velocity/safety fields + 3 timestamp fields after the remissions, got " +
                   std::to_string(f.remaining()) + " fields");
  }
  double forward_safety = 0.0;
  double side_safety = 0.0;
  double turn_axis = 0.0;
  if (!pose(f, laser.laser_pose, "laser pose", err) || !pose(f, laser.robot_pose, "robot pose", err) ||
      !f.finite(laser.translational_velocity_mps, "tv", err) ||
      !f.finite(laser.rotational_velocity_radps, "rv", err) ||
      !f.finite(forward_safety, "forward_safety_dist", err) || !f.finite(side_safety, "side_safety_dist", err) ||
      !f.finite(turn_axis, "turn_axis", err) ||
      !timestamps(f, laser.ipc_timestamp_s, laser.host, laser.logger_timestamp_s, laser.scan.stamp, err) ||
      !f.at_end(err)) {
    return err;
  }
  laser.scan.angle_min_rad = start_angle;
  laser.scan.angle_increment_rad = resolution;
  laser.scan.range_min_m = options.range_min_m;
  laser.scan.range_max_m = max_range > 0.0 ? static_cast<float>(max_range) : options.flaser_range_max_m;
  return line;
}

Result<CarmenLine> parse_odom(Fields& f, std::size_t line_number) {
  CarmenLine line;
  line.kind = CarmenLineKind::kOdometry;
  CarmenOdometry& odom = line.odometry;
  odom.line_number = line_number;
  Error err;
  if (f.remaining() != 9) {
    return f.error("expected 9 fields (x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp), got " +
                   std::to_string(f.remaining()));
  }
  if (!pose(f, odom.pose, "pose", err) || !f.finite(odom.translational_velocity_mps, "tv", err) ||
      !f.finite(odom.rotational_velocity_radps, "rv", err) || !f.finite(odom.acceleration_mps2, "accel", err) ||
      !timestamps(f, odom.ipc_timestamp_s, odom.host, odom.logger_timestamp_s, odom.stamp, err) ||
      !f.at_end(err)) {
    return err;
  }
  return line;
}

}  // namespace

void flaser_beam_geometry(std::size_t beam_count, double& angle_min_rad, double& angle_increment_rad) {
  constexpr double kPi = std::numbers::pi;
  angle_min_rad = -kPi / 2.0;
  switch (beam_count) {
    case 180: case 181: angle_increment_rad = kPi / 180.0; return;
    case 360: case 361: angle_increment_rad = kPi / 360.0; return;
    case 720: case 721: angle_increment_rad = kPi / 720.0; return;
    default:
      angle_increment_rad = beam_count > 1 ? kPi / static_cast<double>(beam_count - 1) : 0.0;
      return;
  }
}

Result<CarmenLine> parse_carmen_line(std::string_view text, std::size_t line_number, const CarmenParseOptions& options) {
  const std::vector<std::string_view> tokens = split_tokens(text);
  CarmenLine line;
  if (tokens.empty()) {
    line.kind = CarmenLineKind::kBlank;
    return line;
  }
  const std::string_view name = tokens.front();
  if (name.front() == '#') {
    line.kind = CarmenLineKind::kComment;
    return line;
  }
  Fields fields(tokens, name, line_number);
  const bool letter = (name.front() >= 'A' && name.front() <= 'Z') || (name.front() >= 'a' && name.front() <= 'z');
  if (!letter) return fields.error("a message name must start with a letter");
  if (name == "FLASER") return parse_flaser(fields, line_number, options);
  if (name == "ROBOTLASER1") return parse_robotlaser1(fields, line_number, options);
  if (name == "ODOM") return parse_odom(fields, line_number);
  if (name == "PARAM") {
    if (tokens.size() < 3) return fields.error("expected at least a name and a value");
    line.kind = CarmenLineKind::kParam;
    line.param_name = std::string(tokens[1]);
    line.param_value = std::string(tokens[2]);
    return line;
  }
  line.kind = CarmenLineKind::kOther;
  line.message_name = std::string(name);
  return line;
}

}  // namespace cairn::drivers
