#include "cairn/daemon/dds_outlet.h"

#include <signal.h>
#include <sys/prctl.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <fstream>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <readerwriterqueue/readerwriterqueue.h>

#include "builtin_interfaces/msg/Time.h"
#include "cairn/core/crc32.h"
#include "cairn/core/latest_value_mailbox.h"
#include "cairn/core/logging.h"
#include "cairn/core/periodic_arrival_predictor.h"
#include "cairn/core/wake_signal.h"
#include "cairn/daemon/point_cloud2_layout.h"
#include "cairn/daemon/shared_memory_supervisor.h"
#include "cairn/daemon/track_drive.h"
#include "cairn/idl/dds/participant.h"
#include "cairn/idl/dds/qos.h"
#include "cairn/idl/dds/reader.h"
#include "cairn/idl/dds/sequence_view.h"
#include "cairn/idl/dds/topic.h"
#include "cairn/idl/dds/writer.h"
#include "cairn_msgs/msg/Command.h"
#include "cairn_msgs/msg/CommandAck.h"
#include "cairn_msgs/msg/Status.h"
#include "geometry_msgs/msg/Twist.h"
#include "cairn/mapping/occupancy_slice.h"
#include "nav_msgs/msg/OccupancyGrid.h"
#include "nav_msgs/msg/Odometry.h"
#include "nav_msgs/msg/Path.h"
#include "sensor_msgs/msg/CompressedImage.h"
#include "sensor_msgs/msg/Imu.h"
#include "sensor_msgs/msg/PointCloud2.h"
#include "tf2_msgs/msg/TFMessage.h"

namespace cairn::daemon {
namespace dds = cairn::idl::dds;
namespace {

constexpr Duration kIdleWait = Duration::milliseconds(20);  // also the command polling period
constexpr std::size_t kMaxPathPoses = 10000;
const char* const kModes[] = {"manual", "explore", "return_home", "idle", "hold"};

builtin_interfaces_msg_dds__Time_ ros_time(Time t) {
  std::int64_t sec = t.ns() / 1000000000;
  std::int64_t rem = t.ns() % 1000000000;
  if (rem < 0) {
    rem += 1000000000;
    --sec;
  }
  return builtin_interfaces_msg_dds__Time_{static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(rem)};
}

std::uint32_t crc_of(std::span<const std::uint8_t> bytes) { return crc32_ieee(std::as_bytes(bytes)); }

// A cloud packed for PointCloud2, handed from the mapping thread to the outlet.
struct PackedCloud {
  Time stamp;
  Time offered;  // CLOCK_MONOTONIC when handed over
  std::string frame_id;
  std::uint32_t width = 0;
  std::vector<std::uint8_t> bytes;
};

struct GridSlot {
  Time stamp;
  mapping::OccupancySlice slice;
};

struct ImuSlot {
  ImuSample sample;
  std::string frame_id;
  std::optional<Time> host_time;  // the measurement's host time when the stage mapped it
};

// PointField_ array whose names point at the static layout's string literals.
template <std::size_t N>
std::vector<sensor_msgs_msg_dds__PointField_> point_fields(const PointFieldLayout (&layout)[N],
                                                           std::vector<std::string>& names) {
  std::vector<sensor_msgs_msg_dds__PointField_> fields(N);
  for (std::size_t i = 0; i < N; ++i) names.emplace_back(layout[i].name);
  for (std::size_t i = 0; i < N; ++i) {
    fields[i].name = dds::string_view_of(names[names.size() - N + i]);
    fields[i].offset = layout[i].offset;
    fields[i].datatype = layout[i].datatype;
    fields[i].count = layout[i].count;
  }
  return fields;
}

// Frame names the outlet's samples point at (the generated structs hold char*).
const std::string kMapFrame = "map";
const std::string kOdomFrame = "odom";

void set_pose(geometry_msgs_msg_dds__Pose_& out, const Rigid3d& T) {
  out.position = {T.translation().x(), T.translation().y(), T.translation().z()};
  const Eigen::Quaterniond& q = T.rotation();
  out.orientation = {q.x(), q.y(), q.z(), q.w()};
}

void set_transform(geometry_msgs_msg_dds__TransformStamped_& out, const builtin_interfaces_msg_dds__Time_& stamp,
                   const std::string& parent, const std::string& child, const Rigid3d& T) {
  out.header.stamp = stamp;
  out.header.frame_id = dds::string_view_of(parent);
  out.child_frame_id = dds::string_view_of(child);
  out.transform.translation = {T.translation().x(), T.translation().y(), T.translation().z()};
  const Eigen::Quaterniond& q = T.rotation();
  out.transform.rotation = {q.x(), q.y(), q.z(), q.w()};
}

// The sample log's form of a transform and of a pose.
nlohmann::json transform_json(const Rigid3d& T) {
  const Eigen::Quaterniond& q = T.rotation();
  return {{"translation", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}
nlohmann::json pose_json(const Rigid3d& T) {
  const Eigen::Quaterniond& q = T.rotation();
  return {{"position", {T.translation().x(), T.translation().y(), T.translation().z()}},
          {"orientation_xyzw", {q.x(), q.y(), q.z(), q.w()}}};
}

// One camera's topic and the mailbox its camera stage fills.
struct CameraChannel {
  std::string source;  // also the frame_id (the tf_static child frame of its mount)
  std::string topic;   // rt/camera/<source>/compressed
  std::optional<dds::Topic> dds_topic;
  std::optional<dds::Writer> writer;
  LatestValueMailbox<CompressedImageFrame> box;
  Time next_frame;  // producer-side rate limit (camera stage thread)
  std::uint64_t seq = 0;
};

}  // namespace

struct DdsOutlet::Impl {
  explicit Impl(const RobotProfile& profile, std::filesystem::path log_path);

  void run();
  bool publish_pending(Time now);
  bool publish_clouds();
  void run_clouds();
  void publish_cloud(const PackedCloud& c, dds::Writer& w, std::vector<sensor_msgs_msg_dds__PointField_>& fields,
                     std::uint32_t point_step, const char* topic, std::uint64_t& counter);
  void publish_status(const HealthSnapshot& h);
  void publish_tf_static();
  void handle_command(const cairn_msgs_msg_dds__Command_& c);
  void publish_odometry_now(const OdometrySample& s);
  void publish_tf_now(const OdometrySample& s);
  void publish_lidar_pose_now(const LidarPoseSample& s);
  void publish_path_now(Time stamp);
  void publish_grid_now(const GridSlot& g);
  void publish_imu_now(const ImuSlot& s);
  void publish_camera_now(CameraChannel& c, const CompressedImageFrame& f);
  void count_write(const Result<void>& r, const char* topic);
  void log_line(nlohmann::json&& j);

  DdsOptions options;
  std::string profile_name;
  std::string base_frame;
  std::vector<std::pair<std::string, Rigid3d>> mounts;  // frame -> T_base_frame

  // Declared before the participant: a RouDi started for it outlives it.
  std::unique_ptr<SharedMemorySupervisor> shared_memory;  // dds.shared_memory; null when off
  dds::Participant participant;
  Time next_shared_memory_poll;
  std::optional<dds::Topic> tf_static_topic, points_topic, map_topic, status_topic, command_topic, ack_topic;
  std::optional<dds::Topic> odom_topic, imu_topic, tf_topic, lidar_odom_topic, path_topic, grid_topic;
  std::optional<dds::Writer> tf_static_writer, points_writer, map_writer, status_writer, ack_writer;
  std::optional<dds::Writer> odom_writer, imu_writer;  // created up front when a source can feed them
  std::optional<dds::Writer> tf_writer, lidar_odom_writer, path_writer;  // with odometry
  std::optional<dds::Writer> grid_writer;  // rt/map, with the map cloud
  mapping::OccupancySliceOptions slice_options;
  std::optional<dds::Reader> command_reader;
  // rt/cmd_vel (teleop) with a drive (set_track_drive).
  TrackDrive* drive = nullptr;
  std::optional<dds::Topic> cmd_vel_topic;
  std::optional<dds::Reader> cmd_vel_reader;
  void handle_velocity_command(const geometry_msgs_msg_dds__Twist_& twist);
  void update_drive_hold();
  bool teleop_allowed() const { return mode == "manual" && !paused; }

  LatestValueMailbox<PackedCloud> sweep_box;
  LatestValueMailbox<PackedCloud> map_box;
  LatestValueMailbox<GridSlot> grid_box;
  LatestValueMailbox<HealthSnapshot> status_box;
  // /odom (and /tf with it) is reliable at IMU rate, so each state is queued, not replaced by the next:
  // a preallocated SPSC ring (at least kOdometryQueueDepth; it rounds up to 2^k - 1); only when the
  // outlet thread fell that far behind is a new one dropped (and counted).
  struct QueuedOdometry {
    OdometrySample sample;
    Time offered;
  };
  static constexpr std::size_t kOdometryQueueDepth = 256;
  moodycamel::ReaderWriterQueue<QueuedOdometry> odom_queue{kOdometryQueueDepth};
  LatestValueMailbox<LidarPoseSample> lidar_pose_box;
  LatestValueMailbox<ImuSlot> imu_box;
  std::vector<std::unique_ptr<CameraChannel>> cameras;  // mailboxes do not move
  WakeSignal wake;
  StageMetrics metrics{"dds_outlet"};
  // dds.handover_spin_us: the outlet thread is awake and polling around each predicted /odom hand-over.
  Duration handover_spin;
  PeriodicArrivalPredictor odom_arrivals;
  void idle(std::uint32_t epoch, Time now);
  // Bulk samples (clouds, the grid, camera images) go out on their own thread, so a small sample
  // (/odom, /tf) never waits behind a multi-MB write.
  WakeSignal clouds_wake;
  StageMetrics clouds_metrics{"dds_outlet.clouds"};
  std::mutex log_mutex;  // the sample log is written by both threads

  // Producer-side throttles (mapping thread).
  Time next_points;
  Time next_map;
  // Outlet thread.
  Time next_status;
  Time next_path;
  double path_period_s = 0.0;
  Rigid3d T_map_odom;  // newest correction from the lidar odometry
  std::vector<geometry_msgs_msg_dds__PoseStamped_> path;
  bool path_changed = false;
  Time last_path_stamp;
  std::uint64_t seq_tf = 0, seq_lidar_odom = 0, seq_path = 0, seq_odom = 0, seq_grid = 0;
  std::string mode = "manual";
  bool paused = false;
  std::vector<std::string> field_names;
  std::vector<sensor_msgs_msg_dds__PointField_> sweep_fields, map_fields;
  std::vector<cairn_msgs_msg_dds__SourceStatus_> status_sources;
  std::vector<cairn_msgs_msg_dds__QueueStatus_> status_queues;
  std::vector<cairn_msgs_msg_dds__StageStatus_> status_stages;
  std::uint64_t seq_points = 0, seq_map = 0, seq_status = 0, seq_ack = 0;
  // Senders retransmit a command until its ack arrives (discovery is asymmetric: the sender may match
  // cairnd's reader before cairnd matches the sender's writer, so a first write can be lost). A repeat of
  // a recent (sender, command_id) is answered with the original ack and not executed again.
  struct AnsweredCommand {
    std::string sender;
    std::uint64_t command_id = 0;
    std::uint8_t kind = 0, result = 0;
    std::string reason, mode;
    bool paused = false;
  };
  static constexpr std::size_t kAnsweredCommandsKept = 64;
  std::deque<AnsweredCommand> answered;  // oldest first
  void publish_ack(const AnsweredCommand& a, bool repeat);
  std::ofstream log;
  Time started = monotonic_now();

  std::atomic<bool> stop_requested{false};
  std::thread thread;
  std::thread clouds_thread;

  std::atomic<std::uint64_t> sweeps_published{0}, sweeps_offered{0}, maps_published{0}, status_published{0},
      odometry_published{0}, tf_published{0}, lidar_odometry_published{0}, paths_published{0}, grids_published{0},
      imu_published{0},
      commands_received{0}, acks_published{0}, write_errors{0}, camera_frames_published{0}, polling_windows{0},
      polled_handovers{0}, odometry_dropped{0}, velocity_commands{0}, velocity_commands_ignored{0};
  RateLimitedLog write_error_log{Duration::seconds(5.0)};
};

namespace {
// Cyclone's SharedMemory group (ddsi_cfgelems.h in 0.10), appended to the profile's configuration: the
// config string takes several comma-separated parts, later ones adding to earlier ones.
constexpr const char* kSharedMemoryConfig =
    "<CycloneDDS><Domain Id=\"any\"><SharedMemory><Enable>true</Enable><LogLevel>warn</LogLevel>"
    "</SharedMemory></Domain></CycloneDDS>";

// The profile's Cyclone configuration; with `shared_memory`, plus the SharedMemory part. Without a
// config_file that is CYCLONEDDS_URI's, which an explicit configuration would otherwise replace.
dds::ParticipantOptions participant_options(const DdsOptions& o, bool shared_memory) {
  std::string config;
  if (!o.config_file.empty()) {
    config = "file://" + std::filesystem::absolute(o.config_file).string();
  } else if (shared_memory) {
    if (const char* uri = std::getenv("CYCLONEDDS_URI")) config = uri;
  }
  if (shared_memory) config += (config.empty() ? "" : ",") + std::string(kSharedMemoryConfig);
  return dds::ParticipantOptions{o.domain_id, config, o.enclave};
}

// Runs before this process has any DDS entity (the probe forks). Null when dds.shared_memory is off.
std::unique_ptr<SharedMemorySupervisor> start_shared_memory(const DdsOptions& o) {
  if (!o.shared_memory) return nullptr;
  SharedMemorySupervisorOptions s;
  s.roudi_command = o.roudi_command;
  s.start_timeout = Duration::seconds(o.roudi_start_timeout_s);
  const dds::ParticipantOptions probe_options = participant_options(o, true);
  auto supervisor = std::make_unique<SharedMemorySupervisor>(s, [&probe_options] {
    const dds::Participant probe(probe_options);
    return true;
  });
  if (!supervisor->usable()) {
    logger("dds")->warn("dds.shared_memory: iceoryx shared memory is off, publishing over UDP only: {}",
                        supervisor->description());
  }
  return supervisor;
}
}  // namespace

DdsOutlet::Impl::Impl(const RobotProfile& profile, std::filesystem::path log_path)
    : options(profile.dds),
      profile_name(profile.name),
      base_frame(profile.base_frame),
      shared_memory(start_shared_memory(profile.dds)),
      participant(participant_options(profile.dds, shared_memory && shared_memory->usable())),
      handover_spin(Duration::nanoseconds(static_cast<std::int64_t>(profile.dds.handover_spin_us * 1e3))) {
  for (const SourceOptions& s : profile.sources) mounts.emplace_back(s.name, s.T_base_sensor);
  field_names.reserve(std::size(kSweepFields) + std::size(kMapFields));
  sweep_fields = point_fields(kSweepFields, field_names);
  map_fields = point_fields(kMapFields, field_names);
  if (!log_path.empty()) {
    log.open(log_path, std::ios::out | std::ios::trunc);
    if (!log) throw std::runtime_error("cannot write the DDS sample log " + log_path.string());
  }

  points_topic.emplace(participant, "rt/points", sensor_msgs_msg_dds__PointCloud2__desc);
  points_writer.emplace(*points_topic, dds::sensor_data_profile());
  if (options.map_points_period_s > 0.0) {
    map_topic.emplace(participant, "rt/map/points", sensor_msgs_msg_dds__PointCloud2__desc);
    dds::QosSettings q = dds::latched_profile(1);
    q.max_blocking = Duration::milliseconds(100);
    map_writer.emplace(*map_topic, q);
    if (options.occupancy_grid) {
      grid_topic.emplace(participant, "rt/map", nav_msgs_msg_dds__OccupancyGrid__desc);
      grid_writer.emplace(*grid_topic, q);
      slice_options.resolution_m = profile.mapping.slice_resolution_m;
      slice_options.obstacle_min_height_m = profile.mapping.slice_obstacle_min_height_m;
      slice_options.obstacle_max_height_m = profile.mapping.slice_obstacle_max_height_m;
    }
  }
  if (options.status_period_s > 0.0) {
    status_topic.emplace(participant, "rt/cairn/status", cairn_msgs_msg_dds__Status__desc);
    status_writer.emplace(*status_topic, dds::default_profile());
  }
  if (options.commands) {
    command_topic.emplace(participant, "rt/cairn/command", cairn_msgs_msg_dds__Command__desc);
    command_reader.emplace(*command_topic, dds::default_profile());
    ack_topic.emplace(participant, "rt/cairn/command_ack", cairn_msgs_msg_dds__CommandAck__desc);
    ack_writer.emplace(*ack_topic, dds::default_profile());
  }
  if (odometry_sources(profile)) {
    odom_topic.emplace(participant, "rt/odom", nav_msgs_msg_dds__Odometry__desc);
    odom_writer.emplace(*odom_topic, dds::default_profile());
    tf_topic.emplace(participant, "rt/tf", tf2_msgs_msg_dds__TFMessage__desc);
    dds::QosSettings tf_qos = dds::default_profile();
    tf_qos.depth = 100;  // tf listeners buffer; a burst at IMU rate must not overwrite unread samples
    tf_writer.emplace(*tf_topic, tf_qos);
    lidar_odom_topic.emplace(participant, "rt/odom/lidar", nav_msgs_msg_dds__Odometry__desc);
    lidar_odom_writer.emplace(*lidar_odom_topic, dds::default_profile());
    path_period_s = profile.odometry.path_period_s;
    if (path_period_s > 0.0) {
      path_topic.emplace(participant, "rt/path", nav_msgs_msg_dds__Path__desc);
      path_writer.emplace(*path_topic, dds::latched_profile(1));
      path.reserve(kMaxPathPoses + 1);
    }
  }
  // Created up front when a source can give IMU samples, so a subscriber has matched before the first one.
  if (std::any_of(profile.sources.begin(), profile.sources.end(), [](const SourceOptions& s) {
        return s.device == DeviceKind::kXsensMti || s.device == DeviceKind::kOuster;
      })) {
    imu_topic.emplace(participant, "rt/imu", sensor_msgs_msg_dds__Imu__desc);
    imu_writer.emplace(*imu_topic, dds::sensor_data_profile());
  }
  if (options.cameras) {
    for (const SourceOptions& s : profile.sources) {
      if (s.device != DeviceKind::kV4l2Camera) continue;
      auto c = std::make_unique<CameraChannel>();
      c->source = s.name;
      c->topic = "rt/camera/" + s.name + "/compressed";
      c->dds_topic.emplace(participant, c->topic, sensor_msgs_msg_dds__CompressedImage__desc);
      c->writer.emplace(*c->dds_topic, dds::sensor_data_profile());
      cameras.push_back(std::move(c));
    }
  }
  if (options.tf_static) {
    tf_static_topic.emplace(participant, "rt/tf_static", tf2_msgs_msg_dds__TFMessage__desc);
    tf_static_writer.emplace(*tf_static_topic, dds::latched_profile(1));
    publish_tf_static();
  }
}

void DdsOutlet::Impl::log_line(nlohmann::json&& j) {
  if (!log.is_open()) return;
  const std::lock_guard<std::mutex> lock(log_mutex);
  log << j.dump() << '\n';
  log.flush();
}

void DdsOutlet::Impl::count_write(const Result<void>& r, const char* topic) {
  if (r.ok()) return;
  write_errors.fetch_add(1, std::memory_order_relaxed);
  metrics.errors.fetch_add(1, std::memory_order_relaxed);
  write_error_log.warn(*logger("dds"), "write on {} failed: {}", topic, r.error().message);
}

void DdsOutlet::Impl::publish_tf_static() {
  std::vector<geometry_msgs_msg_dds__TransformStamped_> transforms(mounts.size());
  const auto stamp = ros_time(realtime_now());
  nlohmann::json logged = nlohmann::json::array();
  for (std::size_t i = 0; i < mounts.size(); ++i) {
    set_transform(transforms[i], stamp, base_frame, mounts[i].first, mounts[i].second);
    nlohmann::json entry = transform_json(mounts[i].second);
    entry["parent"] = base_frame;
    entry["child"] = mounts[i].first;
    logged.push_back(std::move(entry));
  }
  tf2_msgs_msg_dds__TFMessage_ msg{};
  dds::point_at(msg.transforms, transforms.data(), transforms.size());
  count_write(tf_static_writer->write(msg), "rt/tf_static");
  log_line({{"topic", "rt/tf_static"}, {"transforms", std::move(logged)}});
}

void DdsOutlet::Impl::publish_cloud(const PackedCloud& c, dds::Writer& w,
                                    std::vector<sensor_msgs_msg_dds__PointField_>& fields, std::uint32_t point_step,
                                    const char* topic, std::uint64_t& counter) {
  sensor_msgs_msg_dds__PointCloud2_ msg{};
  msg.header.stamp = ros_time(c.stamp);
  msg.header.frame_id = dds::string_view_of(c.frame_id);
  msg.height = 1;
  msg.width = c.width;
  dds::point_at(msg.fields, fields.data(), fields.size());
  msg.is_bigendian = false;
  msg.point_step = point_step;
  msg.row_step = point_step * c.width;
  dds::point_at(msg.data, const_cast<std::uint8_t*>(c.bytes.data()), c.bytes.size());
  msg.is_dense = true;
  count_write(w.write(msg), topic);
  ++counter;
  if (log.is_open()) {
    log_line({{"topic", topic}, {"seq", counter}, {"stamp_sec", msg.header.stamp.sec},
              {"stamp_nanosec", msg.header.stamp.nanosec}, {"frame_id", c.frame_id}, {"width", c.width},
              {"point_step", point_step}, {"data_bytes", c.bytes.size()}, {"data_crc32", crc_of(c.bytes)}});
  }
}

void DdsOutlet::Impl::publish_status(const HealthSnapshot& h) {
  cairn_msgs_msg_dds__Status_ msg{};
  msg.header.stamp = ros_time(realtime_now());
  msg.header.frame_id = dds::string_view_of(base_frame);
  msg.profile = dds::string_view_of(profile_name);
  bool degraded = false;
  status_sources.resize(h.sources.size());
  for (std::size_t i = 0; i < h.sources.size(); ++i) {
    const SourceHealth& s = h.sources[i];
    degraded = degraded || (s.monitored && !s.alive);
    status_sources[i] = {dds::string_view_of(s.name), s.monitored, s.alive, s.critical, s.rate_hz, s.silence_s,
                         s.packets, s.bytes, s.receive_errors, s.truncated};
  }
  status_queues.resize(h.queues.size());
  for (std::size_t i = 0; i < h.queues.size(); ++i) {
    const QueueHealth& q = h.queues[i];
    status_queues[i] = {dds::string_view_of(q.name), dds::string_view_of(q.policy), q.stats.depth, q.stats.high_water,
                        q.stats.capacity, q.stats.pushed, q.stats.dropped, q.stats.full_alarm};
  }
  status_stages.resize(h.threads.size());
  for (std::size_t i = 0; i < h.threads.size(); ++i) {
    const ThreadHealth& t = h.threads[i];
    status_stages[i] = {dds::string_view_of(t.name), t.alive, t.heartbeat_age_s, t.processed, t.errors,
                        t.measured_latency, t.handover_p50_us, t.handover_p99_us, t.processing_p99_us};
  }
  msg.state = !h.all_threads_alive ? cairn_msgs_msg_dds__Status_Constants_STATE_STALLED_
                                   : (degraded ? cairn_msgs_msg_dds__Status_Constants_STATE_DEGRADED_
                                               : cairn_msgs_msg_dds__Status_Constants_STATE_OK_);
  msg.mode = dds::string_view_of(mode);
  msg.paused = paused;
  msg.uptime_s = (monotonic_now() - started).to_seconds();
  dds::point_at(msg.sources, status_sources.data(), status_sources.size());
  dds::point_at(msg.queues, status_queues.data(), status_queues.size());
  dds::point_at(msg.stages, status_stages.data(), status_stages.size());
  msg.cpu_percent = h.process.cpu_percent;
  msg.rss_bytes = h.process.rss_bytes;
  msg.threads = h.process.threads;
  msg.sweeps_published = sweeps_published.load(std::memory_order_relaxed);
  msg.map_voxels = 0;
  msg.commands_received = commands_received.load(std::memory_order_relaxed);
  count_write(status_writer->write(msg), "rt/cairn/status");
  ++seq_status;
  status_published.fetch_add(1, std::memory_order_relaxed);
  if (log.is_open()) {
    nlohmann::json names = nlohmann::json::array();
    for (const SourceHealth& s : h.sources) names.push_back(s.name);
    log_line({{"topic", "rt/cairn/status"}, {"seq", seq_status}, {"profile", profile_name}, {"state", msg.state},
              {"mode", mode}, {"paused", paused}, {"sources", std::move(names)}, {"queues", h.queues.size()},
              {"stages", h.threads.size()}});
  }
}

void DdsOutlet::Impl::handle_command(const cairn_msgs_msg_dds__Command_& c) {
  const std::string sender = c.sender != nullptr ? c.sender : "";
  for (const AnsweredCommand& a : answered) {
    if (a.command_id == c.command_id && a.sender == sender) {
      publish_ack(a, true);
      return;
    }
  }
  commands_received.fetch_add(1, std::memory_order_relaxed);
  const std::string requested_mode = c.mode != nullptr ? c.mode : "";
  std::uint8_t result = cairn_msgs_msg_dds__CommandAck_Constants_ACCEPTED_;
  std::string reason;
  switch (c.kind) {
    case cairn_msgs_msg_dds__Command_Constants_SET_MODE_: {
      bool known = false;
      for (const char* m : kModes) known = known || requested_mode == m;
      if (known) {
        mode = requested_mode;
      } else {
        result = cairn_msgs_msg_dds__CommandAck_Constants_REJECTED_;
        reason = "unknown mode '" + requested_mode + "' (manual, explore, return_home, idle, hold)";
      }
      break;
    }
    case cairn_msgs_msg_dds__Command_Constants_PAUSE_: paused = true; break;
    case cairn_msgs_msg_dds__Command_Constants_RESUME_: paused = false; break;
    case cairn_msgs_msg_dds__Command_Constants_GOTO_WAYPOINT_:
    case cairn_msgs_msg_dds__Command_Constants_SET_SEGMENT_PRIORITY_:
    case cairn_msgs_msg_dds__Command_Constants_SET_COVERAGE_:
      result = cairn_msgs_msg_dds__CommandAck_Constants_UNSUPPORTED_;
      reason = "not executed by this cairnd: waypoints, segment priorities and coverage need the exploration planner";
      break;
    default:
      result = cairn_msgs_msg_dds__CommandAck_Constants_REJECTED_;
      reason = "unknown command kind " + std::to_string(c.kind);
  }
  logger("dds")->info("command {} kind {} from '{}': {}{}", c.command_id, c.kind, sender,
                      result == cairn_msgs_msg_dds__CommandAck_Constants_ACCEPTED_ ? "accepted" : "refused",
                      reason.empty() ? "" : " (" + reason + ")");
  update_drive_hold();
  AnsweredCommand a{sender, c.command_id, c.kind, result, std::move(reason), mode, paused};
  publish_ack(a, false);
  answered.push_back(std::move(a));
  if (answered.size() > kAnsweredCommandsKept) answered.pop_front();
}

// Teleop drives only in manual mode and not paused; otherwise the setpoint is dropped (counted) and the
// drive holds the tracks at zero (update_drive_hold).
void DdsOutlet::Impl::handle_velocity_command(const geometry_msgs_msg_dds__Twist_& twist) {
  if (drive == nullptr || !teleop_allowed()) {
    velocity_commands_ignored.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  velocity_commands.fetch_add(1, std::memory_order_relaxed);
  drive->set_setpoint({twist.linear.x, twist.angular.z}, monotonic_now());
}

void DdsOutlet::Impl::update_drive_hold() {
  if (drive != nullptr) drive->hold(!teleop_allowed());
}

void DdsOutlet::Impl::publish_ack(const AnsweredCommand& a, bool repeat) {
  cairn_msgs_msg_dds__CommandAck_ ack{};
  ack.header.stamp = ros_time(realtime_now());
  ack.header.frame_id = dds::string_view_of(base_frame);
  ack.command_id = a.command_id;
  ack.kind = a.kind;
  ack.result = a.result;
  ack.reason = dds::string_view_of(a.reason);
  ack.mode = dds::string_view_of(a.mode);
  ack.paused = a.paused;
  count_write(ack_writer->write(ack), "rt/cairn/command_ack");
  ++seq_ack;
  acks_published.fetch_add(1, std::memory_order_relaxed);
  log_line({{"topic", "rt/cairn/command_ack"}, {"seq", seq_ack}, {"command_id", a.command_id}, {"kind", a.kind},
            {"result", a.result}, {"reason", a.reason}, {"mode", a.mode}, {"paused", a.paused},
            {"sender", a.sender}, {"repeat", repeat}});
}

void DdsOutlet::Impl::publish_odometry_now(const OdometrySample& s) {
  if (!odom_writer) {
    odom_topic.emplace(participant, "rt/odom", nav_msgs_msg_dds__Odometry__desc);
    odom_writer.emplace(*odom_topic, dds::default_profile());
  }
  nav_msgs_msg_dds__Odometry_ msg{};
  msg.header.stamp = ros_time(s.stamp);
  msg.header.frame_id = dds::string_view_of(kOdomFrame);
  msg.child_frame_id = dds::string_view_of(base_frame);
  set_pose(msg.pose.pose, s.T_odom_base);
  std::copy(s.pose_covariance.begin(), s.pose_covariance.end(), msg.pose.covariance);
  msg.twist.twist.linear = {s.linear_velocity_m_s.x(), s.linear_velocity_m_s.y(), s.linear_velocity_m_s.z()};
  msg.twist.twist.angular = {s.angular_velocity_rad_s.x(), s.angular_velocity_rad_s.y(), s.angular_velocity_rad_s.z()};
  std::copy(s.twist_covariance.begin(), s.twist_covariance.end(), msg.twist.covariance);
  count_write(odom_writer->write(msg), "rt/odom");
  ++seq_odom;
  odometry_published.fetch_add(1, std::memory_order_relaxed);
  if (log.is_open()) {
    nlohmann::json j = pose_json(s.T_odom_base);
    j.update({{"topic", "rt/odom"}, {"seq", seq_odom}, {"stamp_sec", msg.header.stamp.sec},
              {"stamp_nanosec", msg.header.stamp.nanosec}, {"frame_id", kOdomFrame}, {"child_frame_id", base_frame},
              {"linear", {s.linear_velocity_m_s.x(), s.linear_velocity_m_s.y(), s.linear_velocity_m_s.z()}},
              {"angular", {s.angular_velocity_rad_s.x(), s.angular_velocity_rad_s.y(), s.angular_velocity_rad_s.z()}}});
    log_line(std::move(j));
  }
  if (tf_writer) publish_tf_now(s);
}

void DdsOutlet::Impl::publish_tf_now(const OdometrySample& s) {
  geometry_msgs_msg_dds__TransformStamped_ transforms[2]{};
  const auto stamp = ros_time(s.stamp);
  set_transform(transforms[0], stamp, kMapFrame, kOdomFrame, T_map_odom);
  set_transform(transforms[1], stamp, kOdomFrame, base_frame, s.T_odom_base);
  tf2_msgs_msg_dds__TFMessage_ msg{};
  dds::point_at(msg.transforms, transforms, 2);
  count_write(tf_writer->write(msg), "rt/tf");
  ++seq_tf;
  tf_published.fetch_add(1, std::memory_order_relaxed);
  if (log.is_open()) {
    log_line({{"topic", "rt/tf"}, {"seq", seq_tf}, {"stamp_sec", stamp.sec}, {"stamp_nanosec", stamp.nanosec},
              {"map_odom", transform_json(T_map_odom)}, {"odom_base", transform_json(s.T_odom_base)}});
  }
}

void DdsOutlet::Impl::publish_lidar_pose_now(const LidarPoseSample& s) {
  if (s.T_map_odom) T_map_odom = *s.T_map_odom;
  nav_msgs_msg_dds__Odometry_ msg{};
  msg.header.stamp = ros_time(s.stamp);
  msg.header.frame_id = dds::string_view_of(kMapFrame);
  msg.child_frame_id = dds::string_view_of(base_frame);
  set_pose(msg.pose.pose, s.T_map_base);
  count_write(lidar_odom_writer->write(msg), "rt/odom/lidar");
  ++seq_lidar_odom;
  lidar_odometry_published.fetch_add(1, std::memory_order_relaxed);
  if (log.is_open()) {
    nlohmann::json j = pose_json(s.T_map_base);
    j.update({{"topic", "rt/odom/lidar"}, {"seq", seq_lidar_odom}, {"stamp_sec", msg.header.stamp.sec},
              {"stamp_nanosec", msg.header.stamp.nanosec}});
    log_line(std::move(j));
  }
  if (!path_writer) return;
  if (path.size() >= kMaxPathPoses) {
    // Keep the start and the recent half at full rate; thin the older half to every other pose.
    std::size_t out = 0;
    for (std::size_t i = 0; i < path.size(); ++i) {
      if (i >= path.size() / 2 || i % 2 == 0) path[out++] = path[i];
    }
    path.resize(out);
  }
  geometry_msgs_msg_dds__PoseStamped_& pose = path.emplace_back();
  pose.header.stamp = msg.header.stamp;
  pose.header.frame_id = dds::string_view_of(kMapFrame);
  set_pose(pose.pose, s.T_map_base);
  last_path_stamp = s.stamp;
  path_changed = true;
}

void DdsOutlet::Impl::publish_grid_now(const GridSlot& g) {
  const mapping::OccupancySlice& s = g.slice;
  nav_msgs_msg_dds__OccupancyGrid_ msg{};
  msg.header.stamp = ros_time(g.stamp);
  msg.header.frame_id = dds::string_view_of(kMapFrame);
  msg.info.map_load_time = msg.header.stamp;
  msg.info.resolution = static_cast<float>(s.resolution_m);
  msg.info.width = s.width;
  msg.info.height = s.height;
  msg.info.origin.position = {s.origin_m.x(), s.origin_m.y(), 0.0};
  msg.info.origin.orientation = {0.0, 0.0, 0.0, 1.0};
  // int8 cells as the octets of the wire type (-1 -> 255), no copy.
  auto* data = reinterpret_cast<std::uint8_t*>(const_cast<std::int8_t*>(s.cells.data()));
  dds::point_at(msg.data, data, s.cells.size());
  count_write(grid_writer->write(msg), "rt/map");
  ++seq_grid;
  grids_published.fetch_add(1, std::memory_order_relaxed);
  if (log.is_open()) {
    log_line({{"topic", "rt/map"}, {"seq", seq_grid}, {"stamp_sec", msg.header.stamp.sec},
              {"stamp_nanosec", msg.header.stamp.nanosec}, {"resolution", msg.info.resolution}, {"width", s.width},
              {"height", s.height}, {"origin", {s.origin_m.x(), s.origin_m.y()}}, {"occupied", s.occupied_cells},
              {"free", s.free_cells}, {"data_crc32", crc_of(std::span<const std::uint8_t>(data, s.cells.size()))}});
  }
}

void DdsOutlet::Impl::publish_path_now(Time stamp) {
  nav_msgs_msg_dds__Path_ msg{};
  msg.header.stamp = ros_time(stamp);
  msg.header.frame_id = dds::string_view_of(kMapFrame);
  dds::point_at(msg.poses, path.data(), path.size());
  count_write(path_writer->write(msg), "rt/path");
  ++seq_path;
  paths_published.fetch_add(1, std::memory_order_relaxed);
  path_changed = false;
  if (log.is_open()) {
    const auto& last = path.back().pose.position;
    log_line({{"topic", "rt/path"}, {"seq", seq_path}, {"poses", path.size()},
              {"last_position", {last.x, last.y, last.z}}});
  }
}

void DdsOutlet::Impl::publish_imu_now(const ImuSlot& s) {
  if (!imu_writer) {
    imu_topic.emplace(participant, "rt/imu", sensor_msgs_msg_dds__Imu__desc);
    imu_writer.emplace(*imu_topic, dds::sensor_data_profile());
  }
  sensor_msgs_msg_dds__Imu_ msg{};
  msg.header.stamp = ros_time(s.host_time.value_or(s.sample.device_time.value_or(s.sample.receive_time)));
  msg.header.frame_id = dds::string_view_of(s.frame_id);
  if (s.sample.orientation) {
    const Eigen::Quaterniond& q = *s.sample.orientation;
    msg.orientation = {q.x(), q.y(), q.z(), q.w()};
  } else {
    msg.orientation = {0.0, 0.0, 0.0, 1.0};
    msg.orientation_covariance[0] = -1.0;  // REP 145: orientation unknown
  }
  const Eigen::Vector3d& w = s.sample.angular_velocity_rad_s;
  const Eigen::Vector3d& a = s.sample.linear_acceleration_m_s2;
  msg.angular_velocity = {w.x(), w.y(), w.z()};
  msg.linear_acceleration = {a.x(), a.y(), a.z()};
  count_write(imu_writer->write(msg), "rt/imu");
  imu_published.fetch_add(1, std::memory_order_relaxed);
  if (log.is_open()) {
    log_line({{"topic", "rt/imu"}, {"stamp_sec", msg.header.stamp.sec}, {"stamp_nanosec", msg.header.stamp.nanosec},
              {"frame_id", s.frame_id}, {"angular_velocity", {w.x(), w.y(), w.z()}},
              {"linear_acceleration", {a.x(), a.y(), a.z()}}});
  }
}

void DdsOutlet::Impl::publish_camera_now(CameraChannel& c, const CompressedImageFrame& f) {
  sensor_msgs_msg_dds__CompressedImage_ msg{};
  msg.header.stamp = ros_time(f.stamp);
  msg.header.frame_id = dds::string_view_of(c.source);
  msg.format = dds::string_view_of(f.format);
  dds::point_at(msg.data, const_cast<std::uint8_t*>(f.data.data()), f.data.size());
  count_write(c.writer->write(msg), c.topic.c_str());
  ++c.seq;
  camera_frames_published.fetch_add(1, std::memory_order_relaxed);
  if (log.is_open()) {
    log_line({{"topic", c.topic}, {"seq", c.seq}, {"stamp_sec", msg.header.stamp.sec},
              {"stamp_nanosec", msg.header.stamp.nanosec}, {"frame_id", c.source}, {"format", f.format},
              {"width", f.width}, {"height", f.height}, {"camera_sequence", f.camera_sequence},
              {"data_bytes", f.data.size()}, {"data_crc32", crc_of(f.data)}});
  }
}

bool DdsOutlet::Impl::publish_clouds() {
  bool did = false;
  for (const std::unique_ptr<CameraChannel>& c : cameras) {
    if (const CompressedImageFrame* f = c->box.take()) {
      publish_camera_now(*c, *f);
      did = true;
    }
  }
  if (const PackedCloud* c = sweep_box.take()) {
    clouds_metrics.handover_latency.record(monotonic_now() - c->offered);
    const Time t0 = monotonic_now();
    publish_cloud(*c, *points_writer, sweep_fields, kSweepPointStep, "rt/points", seq_points);
    sweeps_published.fetch_add(1, std::memory_order_relaxed);
    clouds_metrics.processing_latency.record(monotonic_now() - t0);
    clouds_metrics.processed.fetch_add(1, std::memory_order_relaxed);
    did = true;
  }
  if (const PackedCloud* c = map_box.take()) {
    publish_cloud(*c, *map_writer, map_fields, kMapPointStep, "rt/map/points", seq_map);
    maps_published.fetch_add(1, std::memory_order_relaxed);
    did = true;
  }
  if (const GridSlot* g = grid_box.take()) {
    publish_grid_now(*g);
    did = true;
  }
  return did;
}

bool DdsOutlet::Impl::publish_pending(Time now) {
  bool did = false;
  if (const LidarPoseSample* l = lidar_pose_box.take()) {
    if (lidar_odom_writer) publish_lidar_pose_now(*l);
    did = true;
  }
  if (path_writer && path_changed && now >= next_path) {
    publish_path_now(last_path_stamp);
    next_path = now + Duration::seconds(path_period_s);
    did = true;
  }
  // A bounded batch, so a backlog of odometry cannot starve the other topics.
  for (int k = 0; k < 32; ++k) {
    const QueuedOdometry* o = odom_queue.peek();
    if (o == nullptr) break;
    odom_arrivals.record(o->offered);
    publish_odometry_now(o->sample);
    odom_queue.pop();
    did = true;
  }
  if (const ImuSlot* i = imu_box.take()) {
    publish_imu_now(*i);
    did = true;
  }
  if (status_writer && now >= next_status) {
    if (const HealthSnapshot* h = status_box.take()) {
      publish_status(*h);
      next_status = now + Duration::seconds(options.status_period_s);
      did = true;
    }
  }
  if (cmd_vel_reader) {
    did = cmd_vel_reader->take_each<geometry_msgs_msg_dds__Twist_>(
              [this](const geometry_msgs_msg_dds__Twist_& t) { handle_velocity_command(t); }) > 0 ||
          did;
  }
  if (command_reader) {
    did = command_reader->take_each<cairn_msgs_msg_dds__Command_>(
              [this](const cairn_msgs_msg_dds__Command_& c) { handle_command(c); }) > 0 ||
          did;
  }
  return did;
}

// Sleeps until new work or, with a spin set and a periodic /odom producer, until just before its next
// predicted hand-over, then polls until it arrives or the window closes (a hand-over caught while polling
// costs neither thread a futex call; a wake-up from the futex costs tens of microseconds on a VM).
void DdsOutlet::Impl::idle(std::uint32_t epoch, Time now) {
  if (handover_spin.ns() > 0) {
    if (const std::optional<Time> next = odom_arrivals.next_arrival(now, handover_spin)) {
      const Time poll_from = *next - handover_spin;
      if (now < poll_from) {
        wake.wait_for(epoch, std::min(kIdleWait, poll_from - now));
        return;
      }
      const Time poll_until = *next + handover_spin;
      polling_windows.fetch_add(1, std::memory_order_relaxed);
      while (wake.epoch() == epoch && monotonic_now() < poll_until) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
      }
      if (wake.epoch() != epoch) polled_handovers.fetch_add(1, std::memory_order_relaxed);
      return;
    }
  }
  wake.wait_for(epoch, kIdleWait);
}

void DdsOutlet::Impl::run() {
  metrics.running.store(true);
  // The timed sleeps before a polling window must end on time (the default timer slack is 50 us).
  if (handover_spin.ns() > 0) prctl(PR_SET_TIMERSLACK, 1000UL, 0UL, 0UL, 0UL);
  while (!stop_requested.load(std::memory_order_acquire)) {
    const std::uint32_t epoch = wake.epoch();
    const Time now = monotonic_now();
    metrics.beat(now);
    if (shared_memory && now >= next_shared_memory_poll) {
      shared_memory->poll();  // logs once if the RouDi cairnd started has died
      next_shared_memory_poll = now + Duration::seconds(1.0);
    }
    if (!publish_pending(now)) idle(epoch, now);
  }
  // Final values (the last lidar pose and path).
  publish_pending(Time::max());
  metrics.beat(monotonic_now());
  metrics.running.store(false);
}

void DdsOutlet::Impl::run_clouds() {
  clouds_metrics.running.store(true);
  while (!stop_requested.load(std::memory_order_acquire)) {
    const std::uint32_t epoch = clouds_wake.epoch();
    clouds_metrics.beat(monotonic_now());
    if (!publish_clouds()) clouds_wake.wait_for(epoch, kIdleWait);
  }
  // Final values (e.g. the map offered by the mapping stage's finish()).
  publish_clouds();
  clouds_metrics.beat(monotonic_now());
  clouds_metrics.running.store(false);
}

namespace {
// Cyclone starts its threads while the participant is created; they inherit this thread's signal mask.
// cairnd takes SIGINT/SIGTERM synchronously in its supervisor, so no other thread may receive them.
class ScopedTerminationSignalsBlocked {
 public:
  ScopedTerminationSignalsBlocked() {
    sigset_t s;
    sigemptyset(&s);
    sigaddset(&s, SIGINT);
    sigaddset(&s, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &s, &previous_);
  }
  ~ScopedTerminationSignalsBlocked() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }

 private:
  sigset_t previous_;
};

std::unique_ptr<DdsOutlet::Impl> make_impl(const RobotProfile& profile, std::filesystem::path log_path) {
  const ScopedTerminationSignalsBlocked blocked;
  return std::make_unique<DdsOutlet::Impl>(profile, std::move(log_path));
}
}  // namespace

DdsOutlet::DdsOutlet(const RobotProfile& profile, std::filesystem::path log_path)
    : impl_(make_impl(profile, std::move(log_path))) {
  const SharedMemorySupervisor* shm = impl_->shared_memory.get();
  logger("dds")->info("DDS outlet on domain {} ({}; {}), topics rt/points{}{}{}{}", profile.dds.domain_id,
                      profile.dds.config_file.empty() ? "Cyclone default config" : profile.dds.config_file.string(),
                      shm == nullptr  ? std::string("dds.shared_memory off")
                      : shm->usable() ? "shared memory on, iceoryx via " + shm->description()
                                      : std::string("dds.shared_memory off: fallback to UDP"),
                      impl_->map_writer ? ", rt/map/points" : "", impl_->status_writer ? ", rt/cairn/status" : "",
                      impl_->command_reader ? ", rt/cairn/command(_ack)" : "",
                      impl_->tf_static_writer ? ", rt/tf_static" : "");
  for (const auto& c : impl_->cameras) {
    logger("dds")->info("DDS outlet: {} (sensor_msgs/CompressedImage, {})", c->topic,
                        profile.dds.camera_max_rate_hz > 0.0
                            ? fmt::format("at most {:.3g} Hz", profile.dds.camera_max_rate_hz)
                            : std::string("every frame"));
  }
}

DdsOutlet::~DdsOutlet() { stop(); }

void DdsOutlet::set_track_drive(TrackDrive* drive) {
  Impl& m = *impl_;
  m.drive = drive;
  if (drive != nullptr && m.options.velocity_commands && !m.cmd_vel_reader) {
    m.cmd_vel_topic.emplace(m.participant, "rt/cmd_vel", geometry_msgs_msg_dds__Twist__desc);
    // Teleop publishers (teleop_twist_keyboard, RViz tools) are reliable/volatile by default; a best-effort
    // one matches too. Only the newest setpoint matters.
    m.cmd_vel_reader.emplace(*m.cmd_vel_topic, dds::default_profile());
  }
  m.update_drive_hold();
}

void DdsOutlet::start() {
  const ScopedTerminationSignalsBlocked blocked;
  impl_->thread = std::thread([this] { impl_->run(); });
  impl_->clouds_thread = std::thread([this] { impl_->run_clouds(); });
}

void DdsOutlet::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->stop_requested.store(true, std::memory_order_release);
  impl_->wake.notify();
  impl_->clouds_wake.notify();
  impl_->thread.join();
  impl_->clouds_thread.join();
}

void DdsOutlet::on_lidar_pose(Time stamp, const Rigid3d& T_map_base, const std::optional<Rigid3d>& T_map_odom) {
  LidarPoseSample& slot = impl_->lidar_pose_box.write_slot();
  slot.stamp = stamp;
  slot.T_map_base = T_map_base;
  slot.T_map_odom = T_map_odom;
  impl_->lidar_pose_box.publish();
  impl_->wake.notify();
}

void DdsOutlet::on_sweep(const PointCloud& sweep) {
  Impl& m = *impl_;
  m.sweeps_offered.fetch_add(1, std::memory_order_relaxed);
  const Time now = monotonic_now();
  if (m.options.points_max_rate_hz > 0.0) {
    if (now < m.next_points) return;
    m.next_points = now + Duration::seconds(1.0 / m.options.points_max_rate_hz);
  }
  PackedCloud& slot = m.sweep_box.write_slot();
  slot.stamp = sweep.frame_time;
  slot.offered = now;
  slot.frame_id = sweep.frame_id;
  slot.width = static_cast<std::uint32_t>(sweep.size());
  pack_sweep(sweep, slot.bytes);
  m.sweep_box.publish();
  m.clouds_wake.notify();
}

bool DdsOutlet::map_wanted(Time now) {
  Impl& m = *impl_;
  if (!m.map_writer) return false;
  if (now < m.next_map) return false;
  m.next_map = now + Duration::seconds(m.options.map_points_period_s);
  return true;
}

void DdsOutlet::on_map(const mapping::VoxelPointCloudAccumulator& map, Time stamp) {
  Impl& m = *impl_;
  if (!m.map_writer) return;
  PackedCloud& slot = m.map_box.write_slot();
  slot.stamp = stamp;
  slot.offered = monotonic_now();
  slot.frame_id = kMapFrame;
  slot.width = static_cast<std::uint32_t>(map.size());
  pack_map(map, slot.bytes);
  m.map_box.publish();
  m.clouds_wake.notify();  // before the slice below: the map must not wait for it
  if (m.grid_writer) {
    GridSlot& grid = m.grid_box.write_slot();
    grid.stamp = stamp;
    grid.slice = mapping::make_occupancy_slice(map, m.slice_options);
    m.grid_box.publish();
  }
  m.clouds_wake.notify();
}

void DdsOutlet::offer_status(const HealthSnapshot& snapshot) {
  impl_->status_box.write_slot() = snapshot;
  impl_->status_box.publish();
  impl_->wake.notify();
}

void DdsOutlet::publish_odometry(const OdometrySample& sample) {
  const Time offered = impl_->handover_spin.ns() > 0 ? monotonic_now() : Time();
  // try_enqueue never allocates: the ring was sized up front.
  if (!impl_->odom_queue.try_enqueue(Impl::QueuedOdometry{sample, offered})) {
    impl_->odometry_dropped.fetch_add(1, std::memory_order_relaxed);
  }
  impl_->wake.notify();
}

void DdsOutlet::publish_imu(const ImuSample& sample, const std::string& frame_id, std::optional<Time> host_time) {
  ImuSlot& slot = impl_->imu_box.write_slot();
  slot.sample = sample;
  slot.frame_id = frame_id;
  slot.host_time = host_time;
  impl_->imu_box.publish();
  impl_->wake.notify();
}

std::optional<std::size_t> DdsOutlet::camera_index(const std::string& source_name) const {
  for (std::size_t i = 0; i < impl_->cameras.size(); ++i) {
    if (impl_->cameras[i]->source == source_name) return i;
  }
  return std::nullopt;
}

CompressedImageFrame* DdsOutlet::camera_frame_slot(std::size_t camera, Time now) {
  CameraChannel& c = *impl_->cameras[camera];
  const double rate = impl_->options.camera_max_rate_hz;
  if (rate > 0.0) {
    if (now < c.next_frame) return nullptr;
    c.next_frame = now + Duration::seconds(1.0 / rate);
  }
  return &c.box.write_slot();
}

void DdsOutlet::publish_camera_frame(std::size_t camera) {
  impl_->cameras[camera]->box.publish();
  impl_->clouds_wake.notify();
}

StageMetrics& DdsOutlet::metrics() { return impl_->metrics; }
StageMetrics& DdsOutlet::clouds_metrics() { return impl_->clouds_metrics; }

DdsOutletStats DdsOutlet::stats() const {
  const Impl& m = *impl_;
  DdsOutletStats s;
  s.sweeps_published = m.sweeps_published.load();
  s.sweeps_offered = m.sweeps_offered.load();
  s.maps_published = m.maps_published.load();
  s.status_published = m.status_published.load();
  s.odometry_published = m.odometry_published.load();
  s.tf_published = m.tf_published.load();
  s.lidar_odometry_published = m.lidar_odometry_published.load();
  s.paths_published = m.paths_published.load();
  s.grids_published = m.grids_published.load();
  s.imu_published = m.imu_published.load();
  s.commands_received = m.commands_received.load();
  s.acks_published = m.acks_published.load();
  s.write_errors = m.write_errors.load();
  s.camera_frames_published = m.camera_frames_published.load();
  s.polling_windows = m.polling_windows.load();
  s.polled_handovers = m.polled_handovers.load();
  s.odometry_dropped = m.odometry_dropped.load();
  s.velocity_commands = m.velocity_commands.load();
  s.velocity_commands_ignored = m.velocity_commands_ignored.load();
  return s;
}

}  // namespace cairn::daemon
