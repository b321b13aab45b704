#include "cairn/daemon/daemon.h"

#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <fstream>
#include <map>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cairn/core/bounded_queue.h"
#include "cairn/core/latency_histogram.h"
#include "cairn/core/logging.h"
#include "cairn/core/object_pool.h"
#include "cairn/core/packet_pool.h"
#include "cairn/daemon/camera_stage.h"
#include "cairn/daemon/dds_outlet.h"
#include "cairn/daemon/dosimeter_stage.h"
#include "cairn/daemon/actuator_angle_feed.h"
#include "cairn/daemon/gpio_edge_stage.h"
#include "cairn/daemon/can_track_encoder_stage.h"
#include "cairn/daemon/device_source.h"
#include "cairn/daemon/health_monitor.h"
#include "cairn/daemon/loop_closure_summary.h"
#include "cairn/daemon/mapping_stage.h"
#include "cairn/daemon/sweep_odometry.h"
#include "cairn/daemon/measurement_queue.h"
#include "cairn/daemon/measurement_sink.h"
#include "cairn/daemon/ouster_stage.h"
#include "cairn/daemon/profile.h"
#include "cairn/daemon/raw_packet_fanout.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/daemon/recorder_stage.h"
#include "cairn/daemon/replay_source.h"
#include "cairn/daemon/sd_notify.h"
#include "cairn/daemon/ti_mmwave_radar_stage.h"
#include "cairn/daemon/track_drive.h"
#include "cairn/daemon/velodyne_stage.h"
#include "cairn/daemon/xsens_stage.h"

namespace cairn::daemon {
namespace {

std::atomic<bool> g_stop_requested{false};

constexpr std::uint32_t kSweepBuffers = 6;
constexpr std::uint32_t kSweepQueueDepth = 4;
constexpr std::size_t kSweepPointCapacity = 400000;  // VLP-32C dual return at 5 Hz fits

// The `data` stream of an Ouster source, when it has one and its metadata is configured.
std::optional<std::uint16_t> ouster_data_stream(const SourceOptions& s, const RawStreamTable& streams) {
  if (s.device != DeviceKind::kOuster || !s.ouster) return std::nullopt;
  return streams.find_by_topic("/" + s.name + "/data");
}

// The `imu` stream of an Ouster source, when it has one.
std::optional<std::uint16_t> ouster_imu_stream(const SourceOptions& s, const RawStreamTable& streams) {
  if (s.device != DeviceKind::kOuster) return std::nullopt;
  return streams.find_by_topic("/" + s.name + "/imu");
}

// Which decoder stage a source gets in this build (none: its bytes are only recorded).
enum class DecoderKind { kNone, kVelodyne, kOuster, kXsens, kCanTracks, kTiRadar, kGpioEdges, kCamera, kOusterImu, kDosimeter };

// `dds`: cameras are decoded only for the outlet's image topics.
DecoderKind decoder_for(const SourceOptions& s, const RawStreamTable& streams, const DdsOutlet* dds) {
  if (is_velodyne(s.device)) return DecoderKind::kVelodyne;
  if (s.device == DeviceKind::kV4l2Camera) {
    return dds != nullptr && dds->camera_index(s.name) ? DecoderKind::kCamera : DecoderKind::kNone;
  }
  switch (s.device) {
    case DeviceKind::kOuster:
      if (ouster_data_stream(s, streams)) return DecoderKind::kOuster;
      return ouster_imu_stream(s, streams) ? DecoderKind::kOusterImu : DecoderKind::kNone;
    case DeviceKind::kXsensMti: return DecoderKind::kXsens;
    case DeviceKind::kCanopenTrackEncoders: return DecoderKind::kCanTracks;
    case DeviceKind::kTiMmwaveRadar: return DecoderKind::kTiRadar;
    case DeviceKind::kGpioIndexPulse: return DecoderKind::kGpioEdges;
    case DeviceKind::kSafecastBgeigie: return DecoderKind::kDosimeter;
    default: return DecoderKind::kNone;
  }
}

template <typename S>
struct NamedStage {
  std::string name;  // thread name ("decode.<source>")
  S* stage = nullptr;
};

// Slot size per device: the largest payload the device sends, so no packet is truncated.
std::uint32_t slot_capacity_for(const SourceOptions& s) {
  switch (s.transport) {
    case TransportKind::kUdp:
      if (is_velodyne(s.device)) return 1536;
      return std::min<std::uint32_t>(s.udp.max_payload_bytes, 65536);
    case TransportKind::kSerial: return std::max<std::uint32_t>(s.serial.read_chunk_bytes, 64);
    case TransportKind::kCan: return 80;  // struct canfd_frame is 72 bytes
    case TransportKind::kGpio: return 64;
    case TransportKind::kV4l2: return s.v4l2.width * s.v4l2.height * 4 + 4096;
    case TransportKind::kReplayOnly: return 65536;
  }
  return 65536;
}

std::uint32_t slot_count_for(const SourceOptions& s, std::uint32_t consumers_depth) {
  const std::uint32_t capacity = slot_capacity_for(s);
  // Enough for every consumer queue to be full plus the slots being processed, capped at ~256 MB.
  const std::uint64_t wanted = static_cast<std::uint64_t>(consumers_depth) + 64;
  const std::uint64_t cap = std::max<std::uint64_t>(8, (256ULL << 20) / capacity);
  return static_cast<std::uint32_t>(std::min(wanted, cap));
}

QueueOverflowPolicy to_queue_policy(OverflowPolicy p) {
  return p == OverflowPolicy::kNeverDrop ? QueueOverflowPolicy::kNeverDrop : QueueOverflowPolicy::kDropOldest;
}

nlohmann::json latency_json(const LatencyHistogram& h) {
  return {{"count", h.count()},
          {"p50", h.quantile(0.5).to_seconds() * 1e6},
          {"p99", h.quantile(0.99).to_seconds() * 1e6},
          {"max", h.max().to_seconds() * 1e6}};
}

OdometrySample odometry_sample(const estimation::OdometryState& state) {
  OdometrySample o;
  o.stamp = state.time;
  o.T_odom_base = state.T_odom_base;
  // nav_msgs/Odometry carries the twist in the child (base) frame.
  o.linear_velocity_m_s = state.T_odom_base.rotation().conjugate() * state.linear_velocity_odom_m_s;
  o.angular_velocity_rad_s = state.angular_velocity_base_rad_s;
  return o;
}

// --save-state / --load-state / --localize / --initial-pose over the profile's loop_closure keys; the
// profile's own combinations were checked when it was loaded, the resulting one is checked here.
void apply_state_overrides(const DaemonOptions& o, LoopClosureOptions& l) {
  if (o.save_state) l.save_state = *o.save_state;
  if (o.load_state) l.load_state = *o.load_state;
  if (o.localize) l.localize = true;
  if (o.initial_pose) l.initial_pose = *o.initial_pose;
  if (o.save_state || o.load_state || o.localize || o.initial_pose) l.enabled = true;
  if (l.localize && l.load_state.empty()) {
    throw std::runtime_error("--localize needs a map to localise in: --load-state FILE or loop_closure.load_state");
  }
}

std::filesystem::path resolve_record_path(const DaemonOptions& o) {
  if (o.record) return o.record->is_absolute() ? *o.record : o.output_dir / *o.record;
  if (o.record_dir) {
    const std::int64_t ns = realtime_now().ns();
    const std::time_t secs = static_cast<std::time_t>(ns / 1000000000);
    std::tm tm{};
    gmtime_r(&secs, &tm);
    char name[64];
    std::strftime(name, sizeof(name), "cairn-%Y%m%dT%H%M%SZ.mcap", &tm);
    return *o.record_dir / name;
  }
  return {};
}

// Everything one run owns, in construction order (destroyed in reverse).
struct Pipeline {
  RobotProfile profile;
  std::unique_ptr<TrackDrive> drive;  // drive.*, live only; before dds: the outlet points at it
  std::atomic<bool> stop_drive{false};
  std::unique_ptr<DdsOutlet> dds;  // profile.dds.enabled; declared early: stages point at it
  std::unique_ptr<RawStreamTable> streams;
  std::vector<std::unique_ptr<PacketPool>> pools;        // per source
  std::vector<std::unique_ptr<RawPacketFanout>> fanouts;  // per source
  std::vector<std::unique_ptr<SourceCounters>> counters;  // per source
  std::vector<std::unique_ptr<BoundedQueue>> queues;      // every queue, for health and lockstep
  std::unique_ptr<ObjectPool<LidarSweep>> sweeps;
  BoundedQueue* sweep_queue = nullptr;
  // Fed by the measurement thread (IMU, tracks) and the mapping thread (sweeps); outlives both.
  std::unique_ptr<SweepOdometry> odometry;
  LatencyHistogram imu_update_time;     // add_imu + handing the pose to the outlet (measurement thread)
  LatencyHistogram imu_to_pose_latency; // live: IMU bytes received -> pose handed to the outlet
  std::vector<std::unique_ptr<StageThread>> decoders;
  std::vector<NamedStage<VelodyneStage>> velodyne_stages;
  std::vector<NamedStage<OusterStage>> ouster_stages;
  std::vector<NamedStage<OusterStage>> ouster_imu_stages;  // Ouster sources with only an imu stream
  std::vector<NamedStage<XsensStage>> xsens_stages;
  std::vector<NamedStage<CanTrackEncoderStage>> can_stages;
  std::vector<NamedStage<TiMmwaveRadarStage>> radar_stages;
  std::vector<NamedStage<GpioEdgeStage>> gpio_stages;
  std::vector<NamedStage<CameraStage>> camera_stages;
  std::vector<NamedStage<DosimeterStage>> dosimeter_stages;
  std::vector<std::unique_ptr<MeasurementQueue<Stamped<ImuSample>>>> imu_queues;
  std::vector<std::unique_ptr<MeasurementQueue<Stamped<TrackEncoderSample>>>> track_queues;
  std::vector<std::unique_ptr<MeasurementQueue<Stamped<RadarDetections>>>> radar_queues;
  std::unique_ptr<StageThread> measurements;
  MeasurementSink* measurement_sink = nullptr;
  // Actuated lidar mounts that take their angle from another source, keyed by that source's name.
  // can_encoder feeds are filled by the CAN stage of that source; gpio_index_pulse feeds wait for the
  // GPIO edge decoder (drivers/gpio), which connects with push_index_pulse(GpioEdge).
  std::map<std::string, std::unique_ptr<ActuatorAngleFeed>> angle_feeds;
  std::unique_ptr<StageThread> mapping;
  MappingStage* mapping_stage = nullptr;
  std::unique_ptr<StageThread> recorder;
  RecorderStage* recorder_stage = nullptr;
  std::vector<std::unique_ptr<DeviceSource>> live_sources;
  std::vector<std::string> unavailable_sources;
  std::unique_ptr<ReplaySource> replay;
  std::atomic<bool> stop_sources{false};

  BoundedQueue& make_queue(const std::string& name, std::uint32_t depth, QueueOverflowPolicy policy, WakeSignal* signal) {
    queues.push_back(std::make_unique<BoundedQueue>(name, depth, policy, signal));
    return *queues.back();
  }

  // Lockstep: every element pushed anywhere has been fully processed. Completion is counted after a
  // stage's downstream pushes, so reading all completions before all pushes makes equality exact.
  bool drained() const {
    std::uint64_t completed = 0;
    for (const auto& q : queues) completed += q->completed_count();
    std::uint64_t pushed = 0;
    for (const auto& q : queues) pushed += q->pushed_count();
    return completed == pushed;
  }
  void wait_drained() const {
    int spins = 0;
    while (!drained()) {
      if (++spins > 100) std::this_thread::yield();
    }
  }
};

void build(Pipeline& p, const DaemonOptions& o, const std::filesystem::path& record_path) {
  const bool replaying = o.replay.has_value();
  const bool back_pressure = replaying && (o.rate <= 0.0 || o.lockstep);
  p.streams = std::make_unique<RawStreamTable>(p.profile);
  if (p.profile.dds.enabled) p.dds = std::make_unique<DdsOutlet>(p.profile, o.dds_log.value_or(std::filesystem::path()));
  const std::size_t n = p.profile.sources.size();

  // Stages first (their wake signals are the queues' consumers).
  p.sweeps = std::make_unique<ObjectPool<LidarSweep>>(kSweepBuffers, [] {
    LidarSweep s;
    s.cloud.reserve(kSweepPointCapacity);
    return s;
  });
  bool any_lidar = false;
  bool any_measurements = false;
  for (const SourceOptions& s : p.profile.sources) {
    const DecoderKind k = decoder_for(s, *p.streams, p.dds.get());
    any_lidar = any_lidar || k == DecoderKind::kVelodyne || k == DecoderKind::kOuster;
    any_measurements = any_measurements || k == DecoderKind::kXsens || k == DecoderKind::kCanTracks ||
                       k == DecoderKind::kTiRadar || k == DecoderKind::kOusterImu ||
                       (k == DecoderKind::kOuster && ouster_imu_stream(s, *p.streams));
    if (s.device == DeviceKind::kOuster && !s.ouster) {
      for (const UdpStreamOptions& stream : s.udp.streams) {
        if (stream.name == "data") {
          logger("daemon")->warn("source '{}' has no ouster.metadata_path: its lidar packets are recorded, not decoded",
                                 s.name);
        }
      }
    }
  }
  const bool record = !record_path.empty();
  const RealtimeOptions& rt = p.profile.realtime;

  for (std::size_t i = 0; i < n; ++i) {
    const SourceOptions& s = p.profile.sources[i];
    const bool decoded = decoder_for(s, *p.streams, p.dds.get()) != DecoderKind::kNone;
    const std::uint32_t consumers = (record ? 1 : 0) + (decoded ? 1 : 0);
    p.pools.push_back(std::make_unique<PacketPool>(s.name, slot_count_for(s, s.queue.depth * consumers),
                                                   slot_capacity_for(s)));
    p.fanouts.push_back(std::make_unique<RawPacketFanout>(*p.pools.back()));
    p.counters.push_back(std::make_unique<SourceCounters>());
  }

  // Odometry: needs the lidar, the IMU and the tracks of odometry_sources() to be decoded here.
  const std::optional<OdometrySources> odometry_in = odometry_sources(p.profile);
  std::optional<MappingOdometry> mapping_odometry;
  if (odometry_in && any_lidar && any_measurements) {
    SweepOdometryOptions so = sweep_odometry_options(p.profile, *odometry_in->imu);
    so.wio.threaded_solver = !o.lockstep;  // lockstep: solves inline, so the result depends on input order only
    p.odometry = std::make_unique<SweepOdometry>(so);
    MappingOdometry mo;
    mo.odometry = p.odometry.get();
    mo.lidar_source_index = static_cast<std::uint32_t>(odometry_in->lidar - p.profile.sources.data());
    const SourceOptions& lidar = *odometry_in->lidar;
    mo.sensor_origin_in_base = lidar_origin_in_base(lidar);
    if (o.write_map) mo.trajectory_path = o.output_dir / "trajectory.tum";
    if (p.profile.loop_closure.enabled) {
      mo.loop_closure = global_slam_3d_options(p.profile.loop_closure);
      mo.loop_closure->lockstep = o.lockstep;  // lockstep replay: reproducible loop closures too
      const LoopClosureOptions& l = p.profile.loop_closure;
      mo.load_state = l.load_state;
      mo.save_state = l.save_state;
      mo.live_map_period_s = l.live_map_period_s;
      if (l.localize) {
        mo.loop_closure->mode = mapping::GlobalSlam3dMode::kLocalization;
        if (const std::optional<std::array<double, 4>>& pose = l.initial_pose) {
          mo.loop_closure->initial_T_world_local = Rigid3d::from_translation_rpy(
              {(*pose)[0], (*pose)[1], (*pose)[2]}, 0.0, 0.0, (*pose)[3] * std::numbers::pi / 180.0);
        } else {
          search_globally_for_the_start(*mo.loop_closure);
        }
      }
    }
    mapping_odometry = mo;
    logger("daemon")->info("odometry: lidar '{}', IMU '{}', tracks '{}' ({})", lidar.name, odometry_in->imu->name,
                           odometry_in->tracks->name, so.discrete ? "discrete" : "continuous-time");
  }

  // Mapping stage, fed by every lidar decoder stage.
  if (any_lidar) {
    p.mapping = std::make_unique<StageThread>("mapping", rt.enabled ? rt.stage_priority - 5 : 0);
    p.sweep_queue = &p.make_queue("sweeps->mapping", kSweepQueueDepth,
                                  back_pressure ? QueueOverflowPolicy::kNeverDrop : QueueOverflowPolicy::kDropOldest,
                                  &p.mapping->wake_signal());
    auto stage = std::make_unique<MappingStage>(p.profile.mapping, *p.sweep_queue, *p.sweeps,
                                                o.write_map ? o.output_dir / "map.ply" : std::filesystem::path(),
                                                mapping_odometry);
    p.mapping_stage = stage.get();
    if (p.dds) stage->set_observer(p.dds.get());
    p.mapping->set_stage(std::move(stage));
  }

  // The consumer of IMU, encoder and radar measurements until odometry exists.
  if (any_measurements) {
    p.measurements = std::make_unique<StageThread>("measurements", rt.enabled ? rt.stage_priority - 5 : 0);
    auto sink = std::make_unique<MeasurementSink>();
    p.measurement_sink = sink.get();
    // The IMU samples of every source (Xsens, Ouster) go out on /imu in the source's frame; the
    // odometry IMU's also feed the odometry, whose state goes out on /odom and /tf.
    const std::string odometry_imu = p.odometry ? odometry_in->imu->name : std::string();
    const std::string odometry_tracks = p.odometry ? odometry_in->tracks->name : std::string();
    WakeSignal* mapping_wake = p.mapping ? &p.mapping->wake_signal() : nullptr;
    if (p.dds || p.odometry) {
      sink->on_imu([outlet = p.dds.get(), odometry = p.odometry.get(), odometry_imu, mapping_wake,
                    lockstep = o.lockstep, live = !replaying, update_time = &p.imu_update_time,
                    imu_to_pose = &p.imu_to_pose_latency](const std::string& source, const Stamped<ImuSample>& s) {
        if (outlet != nullptr) outlet->publish_imu(s.value, source, s.time);
        if (odometry == nullptr || source != odometry_imu) return;
        const Time started = monotonic_now();
        ImuSample sample = s.value;
        sample.receive_time = s.time;  // the host time the stage mapped it to, as the lidar points' times
        if (!odometry->add_imu(sample)) return;
        if (outlet != nullptr) {
          if (const std::optional<estimation::OdometryState> state = odometry->latest()) {
            outlet->publish_odometry(odometry_sample(*state));
          }
        }
        const Time done = monotonic_now();
        update_time->record(done - started);
        if (live) imu_to_pose->record(done - s.value.receive_time);
        if (mapping_wake == nullptr || !odometry->needs_registration_at(s.time)) return;
        mapping_wake->notify();
        if (lockstep && !odometry->wait_until_registered_through(s.time, Duration::seconds(30.0))) {
          logger("daemon")->warn("lockstep: the mapping stage did not register a sweep within 30 s");
        }
      });
    }
    if (p.odometry) {
      sink->on_track_encoders([odometry = p.odometry.get(), odometry_tracks](const std::string& source,
                                                                             const Stamped<TrackEncoderSample>& s) {
        if (source != odometry_tracks) return;
        TrackEncoderSample sample = s.value;
        sample.receive_time = s.time;
        (void)odometry->add_track_encoders(sample);
      });
    }
    p.measurements->set_stage(std::move(sink));
  }

  // Angle feeds of actuated mounts whose angle comes from another source.
  const std::map<std::string, const ActuatorEncoderOptions*> actuator_encoders = [&p] {
    std::map<std::string, const ActuatorEncoderOptions*> m;
    for (const SourceOptions& s : p.profile.sources) {
      if (!s.actuated_mount || s.actuated_mount->angle_source == "constant_speed") continue;
      p.angle_feeds[s.actuated_mount->index_source] = std::make_unique<ActuatorAngleFeed>();
      if (s.actuated_mount->encoder) m[s.actuated_mount->index_source] = &*s.actuated_mount->encoder;
    }
    return m;
  }();
  const auto feed_of = [&p](const std::string& name) -> ActuatorAngleFeed* {
    const auto it = p.angle_feeds.find(name);
    return it == p.angle_feeds.end() ? nullptr : it->second.get();
  };

  for (std::size_t i = 0; i < n; ++i) {
    const SourceOptions& s = p.profile.sources[i];
    const DecoderKind kind = decoder_for(s, *p.streams, p.dds.get());
    if (kind == DecoderKind::kNone) continue;
    const std::string name = "decode." + s.name;
    auto thread = std::make_unique<StageThread>(name, rt.enabled ? rt.stage_priority : 0);
    BoundedQueue& q = p.make_queue(s.name + "->decode", s.queue.depth, to_queue_policy(s.queue.overflow),
                                   &thread->wake_signal());
    const auto index = static_cast<std::uint32_t>(i);
    const auto measurement_queue = [&]() -> BoundedQueue& {
      return p.make_queue(s.name + "->measurements", std::min<std::uint32_t>(s.queue.depth, 8192),
                          to_queue_policy(s.queue.overflow), &p.measurements->wake_signal());
    };
    // This source's IMU samples, drained by the measurement sink.
    const auto new_imu_output = [&]() -> MeasurementQueue<Stamped<ImuSample>>& {
      p.imu_queues.push_back(std::make_unique<MeasurementQueue<Stamped<ImuSample>>>(measurement_queue()));
      p.measurement_sink->add_imu(s.name, *p.imu_queues.back());
      return *p.imu_queues.back();
    };
    switch (kind) {
      case DecoderKind::kVelodyne: {
        ActuatorAngleFeed* feed = s.actuated_mount ? feed_of(s.actuated_mount->index_source) : nullptr;
        auto stage = std::make_unique<VelodyneStage>(s, index, q, *p.pools[i], *p.sweeps, *p.sweep_queue,
                                                     back_pressure, p.stop_sources, feed);
        p.velodyne_stages.push_back({name, stage.get()});
        thread->set_stage(std::move(stage));
        break;
      }
      case DecoderKind::kOuster: {
        const std::optional<std::uint16_t> imu_stream = ouster_imu_stream(s, *p.streams);
        MeasurementQueue<Stamped<ImuSample>>* imu_output = nullptr;
        if (imu_stream) imu_output = &new_imu_output();
        auto stage = std::make_unique<OusterStage>(s, index, *ouster_data_stream(s, *p.streams), q, *p.pools[i],
                                                   *p.sweeps, *p.sweep_queue, back_pressure, p.stop_sources,
                                                   imu_stream, imu_output);
        p.ouster_stages.push_back({name, stage.get()});
        thread->set_stage(std::move(stage));
        break;
      }
      case DecoderKind::kOusterImu: {
        auto stage = std::make_unique<OusterStage>(s, *ouster_imu_stream(s, *p.streams), q, *p.pools[i],
                                                   new_imu_output(), back_pressure, p.stop_sources);
        p.ouster_imu_stages.push_back({name, stage.get()});
        thread->set_stage(std::move(stage));
        break;
      }
      case DecoderKind::kXsens: {
        auto stage = std::make_unique<XsensStage>(s, q, *p.pools[i], new_imu_output(), back_pressure, p.stop_sources,
                                                  &p.counters[i]->frames);
        p.xsens_stages.push_back({name, stage.get()});
        thread->set_stage(std::move(stage));
        break;
      }
      case DecoderKind::kCanTracks: {
        p.track_queues.push_back(
            std::make_unique<MeasurementQueue<Stamped<TrackEncoderSample>>>(measurement_queue()));
        p.measurement_sink->add_track_encoders(s.name, *p.track_queues.back());
        const auto encoder = actuator_encoders.find(s.name);
        auto stage = std::make_unique<CanTrackEncoderStage>(
            s, q, *p.pools[i], *p.track_queues.back(), back_pressure, p.stop_sources, !replaying,
            encoder == actuator_encoders.end() ? nullptr : encoder->second,
            encoder == actuator_encoders.end() ? nullptr : feed_of(s.name));
        p.can_stages.push_back({name, stage.get()});
        thread->set_stage(std::move(stage));
        break;
      }
      case DecoderKind::kTiRadar: {
        p.radar_queues.push_back(std::make_unique<MeasurementQueue<Stamped<RadarDetections>>>(
            measurement_queue(), [] {
              Stamped<RadarDetections> d;
              d.value.detections.reserve(256);
              return d;
            }));
        p.measurement_sink->add_radar(s.name, *p.radar_queues.back());
        auto stage =
            std::make_unique<TiMmwaveRadarStage>(s, q, *p.pools[i], *p.radar_queues.back(), back_pressure,
                                                 p.stop_sources, &p.counters[i]->frames);
        p.radar_stages.push_back({name, stage.get()});
        thread->set_stage(std::move(stage));
        break;
      }
      case DecoderKind::kDosimeter: {
        auto stage = std::make_unique<DosimeterStage>(s, q, *p.pools[i], &p.counters[i]->frames);
        p.dosimeter_stages.push_back({name, stage.get()});
        thread->set_stage(std::move(stage));
        break;
      }
      case DecoderKind::kGpioEdges: {
        auto stage = std::make_unique<GpioEdgeStage>(s, q, *p.pools[i], feed_of(s.name));
        p.gpio_stages.push_back({name, stage.get()});
        thread->set_stage(std::move(stage));
        break;
      }
      case DecoderKind::kCamera: {
        auto stage = std::make_unique<CameraStage>(q, *p.pools[i], *p.dds, *p.dds->camera_index(s.name));
        p.camera_stages.push_back({name, stage.get()});
        thread->set_stage(std::move(stage));
        break;
      }
      case DecoderKind::kNone: break;
    }
    p.fanouts[i]->add_consumer(q);
    p.decoders.push_back(std::move(thread));
  }

  if (record) {
    p.recorder = std::make_unique<StageThread>("recorder", 0);
    std::vector<RecorderInput> inputs;
    for (std::size_t i = 0; i < n; ++i) {
      const SourceOptions& s = p.profile.sources[i];
      BoundedQueue& q = p.make_queue(s.name + "->recorder", s.queue.depth, to_queue_policy(s.queue.overflow),
                                     &p.recorder->wake_signal());
      p.fanouts[i]->add_consumer(q);
      inputs.push_back(RecorderInput{&q, p.pools[i].get()});
    }
    if (record_path.has_parent_path()) std::filesystem::create_directories(record_path.parent_path());
    auto stage = std::make_unique<RecorderStage>(record_path, p.profile, *p.streams, std::move(inputs), o.lockstep);
    p.recorder_stage = stage.get();
    p.recorder->set_stage(std::move(stage));
  }

  if (replaying) {
    std::vector<RawPacketFanout*> fanouts;
    std::vector<SourceCounters*> counters;
    for (std::size_t i = 0; i < n; ++i) {
      fanouts.push_back(p.fanouts[i].get());
      counters.push_back(p.counters[i].get());
    }
    ReplayOptions r;
    r.rate = o.lockstep ? 0.0 : o.rate;
    r.lockstep = o.lockstep;
    p.replay = std::make_unique<ReplaySource>(*o.replay, *p.streams, std::move(fanouts), std::move(counters), r,
                                              [&p] { p.wait_drained(); });
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const SourceOptions& s = p.profile.sources[i];
    try {
      p.live_sources.push_back(open_device_source(s, p.streams->streams_of(i), *p.fanouts[i], *p.counters[i],
                                                  p.profile.realtime.enabled ? p.profile.realtime.source_priority : 0));
    } catch (const std::exception& e) {
      // A robot with one dead sensor must still localise with the others: report it and go on.
      logger("daemon")->error("{}", e.what());
      p.unavailable_sources.push_back(s.name);
    }
  }
  if (p.live_sources.empty()) throw std::runtime_error("no source could be opened; nothing to do");
  if (p.profile.drive.enabled) {
    const SourceOptions& tracks = *p.profile.find_source(p.profile.drive.source);
    try {
      p.drive = std::make_unique<TrackDrive>(p.profile.drive, open_can_frame_sender(tracks));
    } catch (const std::exception& e) {
      // Mapping goes on without a motor command path; the drives' own watchdogs keep them stopped.
      logger("daemon")->error("{}; cairnd sends no motor commands", e.what());
      p.unavailable_sources.push_back("drive");
    }
    if (p.drive) {
      if (p.dds) p.dds->set_track_drive(p.drive.get());
      logger("daemon")->info("drive: track commands every {:.0f} ms on {}; setpoints from {}", p.profile.drive.period_s * 1e3,
                             p.drive->bus(),
                             p.dds && p.profile.dds.velocity_commands ? "rt/cmd_vel (manual mode)"
                                                                       : "nowhere (dds or dds.velocity_commands off): "
                                                                         "zero only");
    }
  }
}

std::vector<StageMetrics*> all_threads(Pipeline& p) {
  std::vector<StageMetrics*> t;
  if (p.replay) t.push_back(&p.replay->metrics());
  for (auto& s : p.live_sources) t.push_back(&s->metrics());
  for (auto& d : p.decoders) t.push_back(&d->metrics());
  if (p.mapping) t.push_back(&p.mapping->metrics());
  if (p.measurements) t.push_back(&p.measurements->metrics());
  if (p.recorder) t.push_back(&p.recorder->metrics());
  if (p.drive) t.push_back(&p.drive->metrics());
  if (p.dds) {
    t.push_back(&p.dds->metrics());
    t.push_back(&p.dds->clouds_metrics());
  }
  return t;
}

nlohmann::json summary_json(const Pipeline& p, const DaemonOptions& o, const std::filesystem::path& record_path) {
  nlohmann::json j;
  j["profile"] = p.profile.name;
  j["mode"] = o.replay ? (o.lockstep ? "replay-lockstep" : "replay") : "live";
  if (o.replay) j["replay"] = o.replay->filename().string();
  for (std::size_t i = 0; i < p.profile.sources.size(); ++i) {
    const SourceCounters& c = *p.counters[i];
    j["sources"][p.profile.sources[i].name] = {
        {"device", to_string(p.profile.sources[i].device)},
        {"packets", c.packets.load()},
        {"bytes", c.bytes.load()},
        {"truncated", c.truncated.load()},
        {"receive_errors", c.receive_errors.load()},
        {"pool_exhausted", c.pool_exhausted.load()},
        {"frames", c.frames.load()},
        {"malformed", c.malformed.load()},
        {"reopen_attempts", c.reopen_attempts.load()}};
  }
  const auto reasons_json = [](const std::map<std::string, std::uint64_t>& reasons) {
    nlohmann::json r = nlohmann::json::object();
    for (const auto& [reason, count] : reasons) r[reason] = count;
    return r;
  };
  const auto clock_json = [](double offset_ns, double drift_ppm, std::uint64_t resets, std::uint64_t outliers) {
    return nlohmann::json{{"offset_s", offset_ns * 1e-9}, {"drift_ppm", drift_ppm}, {"resets", resets},
                          {"outliers", outliers}};
  };
  for (const auto& [name, stage] : p.velodyne_stages) {
    const LidarStageStats s = stage->stats();
    nlohmann::json l = {
        {"packets", s.packets},       {"position_packets", s.position_packets}, {"points", s.points},
        {"points_kept", s.points_kept}, {"sweeps", s.sweeps},                   {"sweeps_dropped", s.sweeps_dropped},
        {"decode_errors", s.decode_errors}, {"errors_by_reason", reasons_json(s.errors_by_reason)},
        {"return_mode_byte", s.last_return_mode}, {"product_id_byte", s.last_product_id},
        {"clock", clock_json(s.clock_offset_ns, s.clock_drift_ppm, s.clock_resets, s.clock_outliers)}};
    if (s.actuated) {
      l["actuated"] = {{"points_without_angle", s.points_without_angle},
                       {"index_pulses_accepted", s.angle_pulses_accepted},
                       {"index_pulses_rejected", s.angle_pulses_rejected},
                       {"encoder_samples", s.angle_encoder_samples},
                       {"encoder_rejected", s.angle_encoder_rejected},
                       {"period_s", s.actuator_period_s},
                       {"partial_sweeps_discarded", s.partial_sweeps_discarded}};
    }
    j["lidar"][name] = std::move(l);
  }
  const auto ouster_imu_json = [&](const OusterImuStageStats& s) {
    return nlohmann::json{{"packets", s.packets}, {"samples", s.samples}, {"samples_lost", s.samples_lost},
                          {"decode_errors", s.decode_errors}, {"errors_by_reason", reasons_json(s.errors_by_reason)},
                          {"acceleration_norm_m_s2", {{"min", s.acceleration_norm_min_m_s2},
                                                      {"mean", s.acceleration_norm_mean_m_s2},
                                                      {"max", s.acceleration_norm_max_m_s2}}},
                          {"angular_rate_max_rad_s", s.angular_rate_max_rad_s},
                          {"clock", clock_json(s.clock_offset_ns, s.clock_drift_ppm, s.clock_resets, s.clock_outliers)}};
  };
  for (const auto& [name, stage] : p.ouster_stages) {
    const OusterStageStats s = stage->stats();
    j["lidar"][name] = {{"packets", s.packets}, {"other_packets", s.other_packets}, {"frames", s.frames},
                        {"incomplete_frames", s.incomplete_frames}, {"points", s.points},
                        {"points_kept", s.points_kept}, {"sweeps", s.sweeps}, {"sweeps_dropped", s.sweeps_dropped},
                        {"decode_errors", s.decode_errors}, {"errors_by_reason", reasons_json(s.errors_by_reason)},
                        {"clock", clock_json(s.clock_offset_ns, s.clock_drift_ppm, s.clock_resets, s.clock_outliers)}};
    if (s.has_imu) j["lidar"][name]["imu"] = ouster_imu_json(s.imu);
  }
  for (const auto& [name, stage] : p.ouster_imu_stages) {
    const OusterStageStats s = stage->stats();
    j["imu"][name] = ouster_imu_json(s.imu);
    j["imu"][name]["other_packets"] = s.other_packets;
  }
  for (const auto& [name, stage] : p.xsens_stages) {
    const XsensStageStats s = stage->stats();
    j["imu"][name] = {{"chunks", s.chunks}, {"bytes", s.bytes}, {"frames", s.frames}, {"mtdata2", s.mtdata2},
                      {"other_frames", s.other_frames}, {"skipped_bytes", s.skipped_bytes},
                      {"unknown_packets", s.unknown_packets}, {"without_imu", s.without_imu},
                      {"samples", s.imu_samples}, {"samples_lost", s.imu_samples_lost},
                      {"decode_errors", s.decode_errors}, {"errors_by_reason", reasons_json(s.errors_by_reason)},
                      {"clock", clock_json(s.clock_offset_ns, s.clock_drift_ppm, s.clock_resets, s.clock_outliers)}};
  }
  for (const auto& [name, stage] : p.can_stages) {
    const CanTrackEncoderStageStats s = stage->stats();
    nlohmann::json nodes = nlohmann::json::array();
    for (const CanNodeStats& node : s.nodes) {
      nodes.push_back({{"node_id", node.node_id}, {"state", node.state}, {"health", node.health},
                       {"heartbeats", node.heartbeats}, {"timeouts", node.timeouts}});
    }
    j["track_encoders"][name] = {
        {"frames", s.frames}, {"signal_frames", s.signal_frames}, {"sync_frames", s.sync_frames},
        {"heartbeat_frames", s.heartbeat_frames}, {"ignored_frames", s.ignored_frames}, {"unpaired", s.unpaired},
        {"samples", s.samples}, {"samples_lost", s.samples_lost}, {"actuator_angles", s.actuator_angles},
        {"decode_errors", s.decode_errors}, {"errors_by_reason", reasons_json(s.errors_by_reason)},
        {"all_operational", s.all_operational}, {"nodes", nodes}};
  }
  for (const auto& [name, stage] : p.radar_stages) {
    const RadarStageStats s = stage->stats();
    j["radar"][name] = {{"chunks", s.chunks}, {"bytes", s.bytes}, {"frames", s.frames}, {"detections", s.detections},
                        {"frames_lost", s.frames_lost}, {"garbage_bytes", s.garbage_bytes},
                        {"truncated_frames", s.truncated_frames}, {"missed_frames", s.missed_frames},
                        {"decode_errors", s.decode_errors}, {"errors_by_reason", reasons_json(s.errors_by_reason)}};
  }
  for (const auto& [name, stage] : p.dosimeter_stages) {
    const DosimeterStageStats d = stage->stats();
    j["dosimeter"][name] = {{"chunks", d.chunks},
                            {"lines", d.lines},
                            {"readings", d.readings},
                            {"valid_readings", d.valid_readings},
                            {"decode_errors", d.decode_errors},
                            {"overlong_lines", d.overlong_lines},
                            {"last_cpm", d.last_cpm},
                            {"last_dose_rate_usv_h", d.last_dose_rate_usv_h},
                            {"max_dose_rate_usv_h", d.max_dose_rate_usv_h},
                            {"last_error", d.last_error}};
  }
  for (const auto& [name, stage] : p.gpio_stages) {
    const GpioEdgeStageStats s = stage->stats();
    j["gpio"][name] = {{"records", s.records}, {"pulses", s.pulses}, {"other_direction", s.other_direction},
                       {"feed_overflows", s.feed_overflows}, {"decode_errors", s.decode_errors},
                       {"errors_by_reason", reasons_json(s.errors_by_reason)}};
  }
  for (const auto& [name, stage] : p.camera_stages) {
    const CameraStageStats s = stage->stats();
    j["camera"][name] = {{"records", s.records}, {"published", s.published}, {"skipped", s.skipped},
                         {"errors", s.errors}, {"errors_by_reason", reasons_json(s.errors_by_reason)}};
  }
  if (p.measurement_sink) {
    for (const MeasurementStreamStats& m : p.measurement_sink->stats()) {
      const bool any = m.samples > 0;
      j["measurements"][m.name] = {
          {"kind", m.kind}, {"samples", m.samples}, {"device_clock_samples", m.device_clock_samples},
          {"span_s", any ? (m.last_time - m.first_time).to_seconds() : 0.0},
          {"rate_hz", any && m.last_time > m.first_time
                          ? static_cast<double>(m.samples - 1) / (m.last_time - m.first_time).to_seconds()
                          : 0.0}};
    }
  }
  if (p.mapping_stage) {
    const MappingStats m = p.mapping_stage->stats();
    j["map"] = {{"sweeps", m.sweeps}, {"points_in", m.points_in}, {"points_inserted", m.points_inserted},
                {"voxels", m.voxels}, {"voxel_size_m", p.profile.mapping.voxel_size_m},
                {"file", p.mapping_stage->map_written() ? "map.ply" : ""}, {"sweeps_at_origin", m.sweeps_at_origin},
                {"sweeps_at_odometry_pose", m.sweeps_registered}, {"sweeps_not_mapped", m.sweeps_not_mapped},
                {"live_map_reassemblies", m.live_map_reassemblies},
                {"live_map_reassembly_max_s", m.live_map_reassembly_max_s},
                {"live_map_reassembly_total_s", m.live_map_reassembly_total_s}};
  }
  if (p.mapping_stage) {
    if (const std::optional<mapping::GlobalSlam3dStatistics> l = p.mapping_stage->loop_closure_stats()) {
      j["loop_closure"] = loop_closure_summary_json(*l, p.mapping_stage->state_files());
    }
  }
  if (p.odometry) {
    const SweepOdometryStats s = p.odometry->stats();
    const estimation::WheelInertialOdometryStats w = p.odometry->wheel_inertial_stats();
    j["odometry"] = {
        {"continuous_time", p.profile.odometry.continuous_time},
        {"lidar", {{"sweeps_queued", s.sweeps_queued}, {"sweeps_registered", s.sweeps_registered},
                   {"sweeps_forced", s.sweeps_forced}, {"sweeps_rejected", s.sweeps_rejected},
                   {"sweeps_before_odometry", s.sweeps_before_odometry},
                   {"solve_time_s", s.solve_time_s}}},
        {"wheel_inertial", {{"initialised", w.initialised}, {"imu_samples", w.imu_samples},
                            {"imu_rejected", w.imu_rejected}, {"track_samples", w.track_samples},
                            {"track_rejected", w.track_rejected}, {"keyframes", w.keyframes}, {"solves", w.solves},
                            {"rest_keyframes", w.rest_keyframes}}},
        {"trajectory", p.mapping_stage && o.write_map ? "trajectory.tum" : ""},
        {"imu_update_us", latency_json(p.imu_update_time)}};
    if (!o.replay) j["odometry"]["imu_to_pose_us"] = latency_json(p.imu_to_pose_latency);
  }
  if (p.recorder_stage) {
    const RecorderStats r = p.recorder_stage->stats();
    j["recording"] = {{"file", record_path.filename().string()}, {"messages", r.messages}, {"bytes", r.bytes},
                      {"chunks", r.chunks}, {"write_errors", r.write_errors}};
  }
  for (const auto& q : p.queues) {
    const QueueStats s = q->stats();
    j["queues"][q->name()] = {{"policy", to_string(q->policy())}, {"pushed", s.pushed}, {"dropped", s.dropped}};
  }
  if (p.dds) {
    const DdsOutletStats d = p.dds->stats();
    j["dds"] = {{"sweeps_offered", d.sweeps_offered}, {"sweeps_published", d.sweeps_published},
                {"maps_published", d.maps_published}, {"status_published", d.status_published},
                {"odometry_published", d.odometry_published}, {"tf_published", d.tf_published},
                {"lidar_odometry_published", d.lidar_odometry_published}, {"paths_published", d.paths_published},
                {"grids_published", d.grids_published},
                {"commands_received", d.commands_received}, {"acks_published", d.acks_published},
                {"write_errors", d.write_errors}, {"camera_frames_published", d.camera_frames_published},
                {"polling_windows", d.polling_windows}, {"polled_handovers", d.polled_handovers},
                {"odometry_dropped", d.odometry_dropped}, {"velocity_commands", d.velocity_commands},
                {"velocity_commands_ignored", d.velocity_commands_ignored}};
  }
  if (p.drive) {
    const TrackDriveStats d = p.drive->stats();
    j["drive"] = {{"bus", p.drive->bus()},           {"cycles", d.cycles},
                  {"setpoints", d.setpoints},        {"frames_sent", d.frames_sent},
                  {"send_errors", d.send_errors},    {"deadman_cycles", d.deadman_cycles},
                  {"held_cycles", d.held_cycles},    {"saturated_cycles", d.saturated_cycles},
                  {"last_left_m_s", d.last_left_m_s}, {"last_right_m_s", d.last_right_m_s}};
  }
  if (!p.unavailable_sources.empty()) j["unavailable_sources"] = p.unavailable_sources;
  return j;
}

void print_human_summary(const nlohmann::json& s, const HealthSnapshot& h, Duration wall, Duration recorded) {
  fmt::print("cairnd {} — profile {}\n", s.value("mode", ""), s.value("profile", ""));
  for (const auto& [name, src] : s["sources"].items()) {
    fmt::print("  source {:<10} {:<22} {:>8} packets {:>12} bytes  errors {}  truncated {}\n", name,
               src["device"].get<std::string>(), src["packets"].get<std::uint64_t>(), src["bytes"].get<std::uint64_t>(),
               src["receive_errors"].get<std::uint64_t>(), src["truncated"].get<std::uint64_t>());
  }
  if (s.contains("lidar")) {
    for (const auto& [name, l] : s["lidar"].items()) {
      if (!l.contains("return_mode_byte")) {  // Ouster
        fmt::print("  {:<17} decoded {} packets, {} frames ({} incomplete), {} points ({} in range), {} sweeps, "
                   "{} decode errors\n",
                   name, l["packets"].get<std::uint64_t>(), l["frames"].get<std::uint64_t>(),
                   l["incomplete_frames"].get<std::uint64_t>(), l["points"].get<std::uint64_t>(),
                   l["points_kept"].get<std::uint64_t>(), l["sweeps"].get<std::uint64_t>(),
                   l["decode_errors"].get<std::uint64_t>());
        if (l.contains("imu")) {
          fmt::print("  {:<17} {} imu samples from {} packets, {} decode errors\n", name,
                     l["imu"]["samples"].get<std::uint64_t>(), l["imu"]["packets"].get<std::uint64_t>(),
                     l["imu"]["decode_errors"].get<std::uint64_t>());
        }
        continue;
      }
      fmt::print("  {:<17} decoded {} packets ({} position), {} points ({} in range), {} sweeps, {} decode errors, "
                 "return mode 0x{:02x}, product 0x{:02x}\n",
                 name, l["packets"].get<std::uint64_t>(), l["position_packets"].get<std::uint64_t>(),
                 l["points"].get<std::uint64_t>(), l["points_kept"].get<std::uint64_t>(), l["sweeps"].get<std::uint64_t>(),
                 l["decode_errors"].get<std::uint64_t>(), l["return_mode_byte"].get<std::uint32_t>(),
                 l["product_id_byte"].get<std::uint32_t>());
    }
  }
  for (const char* section : {"imu", "track_encoders", "radar"}) {
    if (!s.contains(section)) continue;
    for (const auto& [name, d] : s[section].items()) {
      const std::uint64_t count = d.contains("samples") ? d["samples"].get<std::uint64_t>() : d["frames"].get<std::uint64_t>();
      fmt::print("  {:<17} {} {} {}, {} decode errors\n", name, count, section,
                 d.contains("samples") ? "samples" : "frames", d["decode_errors"].get<std::uint64_t>());
    }
  }
  if (s.contains("map")) {
    const auto& m = s["map"];
    fmt::print("  map               {} sweeps, {} points -> {} voxels of {} m{}\n", m["sweeps"].get<std::uint64_t>(),
               m["points_inserted"].get<std::uint64_t>(), m["voxels"].get<std::uint64_t>(),
               m["voxel_size_m"].get<double>(),
               m["file"].get<std::string>().empty() ? "" : ", written to " + m["file"].get<std::string>());
  }
  if (s.contains("odometry")) {
    const auto& l = s["odometry"]["lidar"];
    const auto& w = s["odometry"]["wheel_inertial"];
    fmt::print("  odometry          {} of {} sweeps registered ({:.1f} s solving), {} IMU samples, {} keyframes{}\n",
               l["sweeps_registered"].get<std::uint64_t>(), l["sweeps_queued"].get<std::uint64_t>(),
               l["solve_time_s"].get<double>(), w["imu_samples"].get<std::uint64_t>(),
               w["keyframes"].get<std::uint64_t>(),
               s["odometry"]["trajectory"].get<std::string>().empty()
                   ? ""
                   : ", poses written to " + s["odometry"]["trajectory"].get<std::string>());
    const auto& u = s["odometry"]["imu_update_us"];
    fmt::print("  odometry latency  IMU sample -> pose p50 {:.0f} us p99 {:.0f} us (update){}\n", u["p50"].get<double>(),
               u["p99"].get<double>(),
               s["odometry"].contains("imu_to_pose_us")
                   ? fmt::format(", bytes received -> pose p50 {:.0f} us p99 {:.0f} us",
                                 s["odometry"]["imu_to_pose_us"]["p50"].get<double>(),
                                 s["odometry"]["imu_to_pose_us"]["p99"].get<double>())
                   : std::string());
  }
  if (s.contains("recording")) {
    const auto& r = s["recording"];
    fmt::print("  recording         {} messages, {} chunks -> {}\n", r["messages"].get<std::uint64_t>(),
               r["chunks"].get<std::uint64_t>(), r["file"].get<std::string>());
  }
  std::uint64_t drops = 0;
  for (const auto& [name, q] : s["queues"].items()) drops += q["dropped"].get<std::uint64_t>();
  fmt::print("  queues            {} dropped\n", drops);
  for (const ThreadHealth& t : h.threads) {
    if (t.measured_latency) {
      fmt::print("  thread {:<16} {:>8} items  hand-over p50 {:.0f} us p99 {:.0f} us, processing p99 {:.0f} us\n",
                 t.name, t.processed, t.handover_p50_us, t.handover_p99_us, t.processing_p99_us);
    } else {
      fmt::print("  thread {:<16} {:>8} items\n", t.name, t.processed);
    }
  }
  const double rtf = wall.to_seconds() > 0 ? recorded.to_seconds() / wall.to_seconds() : 0.0;
  fmt::print("  wall time {:.2f} s, recorded time {:.2f} s ({:.1f}x real time), cpu {:.0f}%, rss {:.0f} MB\n",
             wall.to_seconds(), recorded.to_seconds(), rtf, h.process.cpu_percent,
             static_cast<double>(h.process.rss_bytes) / 1e6);
}

}  // namespace

void request_daemon_stop() { g_stop_requested.store(true); }

int run_daemon(const DaemonOptions& options) {
  auto log = logger("daemon");
  g_stop_requested.store(false);
  Pipeline p;
  std::filesystem::path record_path;
  try {
    p.profile = load_robot_profile(options.config);
    apply_state_overrides(options, p.profile.loop_closure);
    std::filesystem::create_directories(options.output_dir);
    record_path = resolve_record_path(options);
    build(p, options, record_path);
  } catch (const std::exception& e) {
    log->error("start-up failed: {}", e.what());
    return 1;
  }

  // Signals are taken synchronously by this supervisor thread only: block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  const Time started = monotonic_now();
  const StallInjection* stall = options.stall ? &*options.stall : nullptr;
  if (p.dds) p.dds->start();
  if (p.recorder) p.recorder->start(stall);
  if (p.mapping) p.mapping->start(stall);
  if (p.measurements) p.measurements->start(stall);
  for (auto& d : p.decoders) d->start(stall);
  for (auto& s : p.live_sources) s->start(p.stop_sources);
  if (p.drive) p.drive->start(p.stop_drive);
  if (p.replay) p.replay->start(p.stop_sources);

  std::vector<const SourceCounters*> counters;
  for (auto& c : p.counters) counters.push_back(c.get());
  std::vector<const BoundedQueue*> queues;
  for (auto& q : p.queues) queues.push_back(q.get());
  HealthMonitor health(p.profile, counters, all_threads(p), queues, started);

  SdNotifier notifier;
  const auto watchdog = notifier.watchdog_interval();
  (void)notifier.ready();  // no-op outside systemd; a lost datagram cannot be retried usefully
  log->info("running profile '{}' ({} sources{}{})", p.profile.name, p.profile.sources.size(),
            options.replay ? ", replay " + options.replay->string() : "",
            record_path.empty() ? "" : ", recording " + record_path.string());

  Duration health_period = Duration::seconds(p.profile.health.period_s);
  if (watchdog && *watchdog / 2 < health_period) health_period = *watchdog / 2;
  Time next_health = started + health_period;
  bool warned_realtime = false;
  int stop_signal = 0;
  HealthSnapshot last;
  while (true) {
    const timespec wait{0, 20 * 1000 * 1000};
    const int sig = sigtimedwait(&signals, nullptr, &wait);
    if (sig == SIGINT || sig == SIGTERM) {
      stop_signal = sig;
      break;
    }
    if (g_stop_requested.load()) break;
    if (p.replay && p.replay->finished()) break;
    const Time now = monotonic_now();
    if (options.run_duration && now - started >= *options.run_duration) break;
    if (now < next_health) continue;
    next_health = now + health_period;
    last = health.sample(now);
    if (p.dds) p.dds->offer_status(last);
    (void)notifier.status(last.one_line());
    // A stalled thread stops the pet, so systemd restarts the process. A silent sensor does not: a
    // restart would not bring it back and would lose the map.
    if (last.all_threads_alive) (void)notifier.watchdog();
    log->debug("{}", last.one_line());
    if (!warned_realtime) {
      bool refused = false;
      for (auto& d : p.decoders) refused = refused || d->realtime_refused();
      for (auto& s : p.live_sources) refused = refused || s->realtime_refused();
      if (refused) {
        log->warn("real-time priorities were refused (no CAP_SYS_NICE / RLIMIT_RTPRIO); running with normal "
                  "scheduling — latency is not bounded");
      }
      warned_realtime = true;
    }
  }

  // A replay that reached its end: let every stage finish what it was handed (stages waiting on back
  // pressure would drop it once the sources stop); a signal cuts this short.
  if (stop_signal == 0 && p.replay && p.replay->finished()) {
    const timespec poll{0, 5 * 1000 * 1000};
    while (!p.drained()) {
      const int sig = sigtimedwait(&signals, nullptr, &poll);
      if (sig == SIGINT || sig == SIGTERM) {
        stop_signal = sig;
        break;
      }
    }
  }
  const Time stopping = monotonic_now();
  (void)notifier.stopping();
  if (stop_signal != 0) log->info("{} received: draining and stopping", stop_signal == SIGINT ? "SIGINT" : "SIGTERM");
  // The drives first: their last command is zero, while the bus is still open.
  p.stop_drive.store(true);
  if (p.drive) p.drive->join();
  p.stop_sources.store(true);
  for (auto& s : p.live_sources) s->join();
  if (p.replay) p.replay->join();
  for (auto& d : p.decoders) d->close_inputs();
  for (auto& d : p.decoders) d->join();
  if (p.mapping) {
    p.mapping->close_inputs();
    p.mapping->join();
  }
  if (p.measurements) {
    p.measurements->close_inputs();
    p.measurements->join();
  }
  if (p.recorder) {
    p.recorder->close_inputs();
    p.recorder->join();
  }
  if (p.dds) p.dds->stop();  // after the stages: publishes the final map
  const Time stopped = monotonic_now();
  last = health.sample(stopped);

  const nlohmann::json summary = summary_json(p, options, record_path);
  try {
    std::ofstream out(options.output_dir / "summary.json");
    out << summary.dump(2) << "\n";
  } catch (const std::exception& e) {
    log->error("could not write summary.json: {}", e.what());
  }
  Duration recorded;
  if (p.replay) recorded = p.replay->stats().last_log_time - p.replay->stats().first_log_time;
  else recorded = stopping - started;
  if (options.print_summary) print_human_summary(summary, last, stopped - started, recorded);
  log->info("stopped in {:.3f} s after the stop request", (stopped - stopping).to_seconds());
  return 0;
}

}  // namespace cairn::daemon
