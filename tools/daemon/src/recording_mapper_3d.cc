#include "cairn/daemon/recording_mapper_3d.h"

#include <algorithm>
#include <chrono>
#include <deque>
#include <exception>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "cairn/core/device_clock_model.h"
#include "cairn/core/mcap_reader.h"
#include "cairn/core/point_cloud.h"
#include "cairn/daemon/occupancy_image.h"
#include "cairn/daemon/raw_stream_table.h"
#include "cairn/daemon/sweep_odometry.h"
#include "cairn/drivers/can/track_encoder_decoder.h"
#include "cairn/drivers/gpio/gpio_edge_record.h"
#include "cairn/drivers/velodyne/actuated_sweep_assembler.h"
#include "cairn/drivers/velodyne/actuator_angle_model.h"
#include "cairn/drivers/velodyne/velodyne_packet_decoder.h"
#include "cairn/drivers/velodyne/velodyne_time_reconstructor.h"
#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_imu_sample.h"
#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"
#include "cairn/drivers/xsens/xsens_xbus_frame.h"
#include "cairn/daemon/velodyne_source_options.h"
#include "cairn/mapping/chunked_point_cloud_map.h"
#include "cairn/mapping/occupancy_slice.h"
#include "cairn/mapping/point_cloud_ply.h"
#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::daemon {
namespace {

constexpr std::size_t kVelodyneDataBytes = 1206;

const SourceOptions* first_source(const RobotProfile& profile, bool (*match)(const SourceOptions&)) {
  for (const SourceOptions& s : profile.sources) {
    if (match(s)) return &s;
  }
  return nullptr;
}

bool is_actuated_velodyne(const SourceOptions& s) { return is_velodyne(s.device) && s.actuated_mount.has_value(); }
bool is_xsens(const SourceOptions& s) { return s.device == DeviceKind::kXsensMti; }
bool is_tracks(const SourceOptions& s) { return s.device == DeviceKind::kCanopenTrackEncoders; }

drivers::ActuatorAngleModelOptions angle_options(const ActuatedMountOptions& mount) {
  drivers::ActuatorAngleModelOptions o;
  o.nominal_rate_hz = mount.nominal_rate_hz;
  return o;
}

drivers::TrackEncoderConfig track_config(const SourceOptions& source) {
  if (source.track_encoders) return *source.track_encoders;
  return drivers::make_canopen_tpdo_config(drivers::CanopenTpdoPreset{});
}

// The index_source of a gpio_index_pulse mount; nullptr for constant_speed.
const SourceOptions* index_source_of(const RobotProfile& profile, const SourceOptions& lidar) {
  if (lidar.actuated_mount->angle_source != "gpio_index_pulse") return nullptr;
  return profile.find_source(lidar.actuated_mount->index_source);
}

enum class Role : std::uint8_t { kNone, kLidar, kImu, kTracks, kIndex };

class Mapper final : public drivers::XbusFrameSink {
 public:
  Mapper(const SourceOptions& lidar, const SourceOptions& imu, const SourceOptions& tracks,
         const SourceOptions* index, const RobotProfile& profile, const RecordingMapper3dOptions& options)
      : options_(options),
        lidar_(lidar),
        constant_speed_(index == nullptr),
        index_gpio_(index != nullptr ? index->gpio : GpioTransportOptions{}),
        odometry_(odometry_options(options, imu)),
        decoder_(drivers::VelodyneCalibration::builtin(velodyne_model(lidar.device)), velodyne_decoder_options(lidar)),
        unwrap_(drivers::VelodyneTimeReconstructor::Mode::kMonotonicUnwrap),
        assembler_(actuated_sweep_options(lidar)),
        angles_(angle_options(*lidar.actuated_mount)),
        tracks_(track_config(tracks)),
        sensor_origin_(lidar_origin_in_base(lidar)) {
    points_.reserve(drivers::VelodynePacketDecoder::kMaxPointsPerPacket);
    if (options.back_end != nullptr) {
      slam_ = options.back_end;
    } else if (options.loop_closure) {
      mapping::GlobalSlam3dOptions slam = *options.loop_closure;
      slam.lockstep = true;  // offline: the same recording always gives the same map
      own_slam_ = std::make_unique<mapping::GlobalSlam3d>(slam);
      slam_ = own_slam_.get();
    }
    if (slam_ != nullptr) {
      loaded_stamps_ = slam_->trajectory_stamps();
      if (!loaded_stamps_.empty()) skip_through_ = loaded_stamps_.back();
    }
    if (!options.map_dir.empty()) {
      mapping::VoxelAccumulatorOptions map;
      map.voxel_size_m = profile.mapping.voxel_size_m;
      map.max_points = profile.mapping.max_points;
      map.min_range_m = lidar.lidar ? lidar.lidar->min_range_m : 0.3;
      map.max_range_m = lidar.lidar ? lidar.lidar->max_range_m : 120.0;
      if (slam_ != nullptr) {
        mapping::ChunkedPointCloudMapOptions chunks;
        chunks.voxels = map;
        chunked_map_ = std::make_unique<mapping::ChunkedPointCloudMap>(chunks);
      } else {
        map_ = std::make_unique<mapping::VoxelPointCloudAccumulator>(map);
      }
      slice_.resolution_m = profile.mapping.slice_resolution_m;
      slice_.obstacle_min_height_m = profile.mapping.slice_obstacle_min_height_m;
      slice_.obstacle_max_height_m = profile.mapping.slice_obstacle_max_height_m;
    }
  }

  void add_lidar(Time receive_time, std::span<const std::byte> bytes) {
    if (bytes.size() != kVelodyneDataBytes) return;  // position packets (and anything else) are not needed
    points_.clear();
    const auto info = decoder_.decode(bytes, drivers::VelodyneReturnSelection::kAll, points_);
    if (!info) {
      ++result_.decode_errors;
      return;
    }
    ++result_.lidar_packets;
    const Time device_time = unwrap_.reconstruct(info->timestamp_us_past_hour, receive_time);
    clock_.observe(device_time, receive_time);
    const Time packet_time = clock_.to_host(device_time).value_or(receive_time);
    if (constant_speed_) {
      // As VelodyneStage: θ = 2π·rate·(t − t₀) from the first data packet.
      if (!angle_start_) angle_start_ = packet_time;
      const double angle =
          2.0 * std::numbers::pi * lidar_.actuated_mount->nominal_rate_hz * (packet_time - *angle_start_).to_seconds();
      (void)angles_.add_encoder_sample(packet_time, angle);
    }
    assembler_.add_packet(packet_time, points_, angles_, [this](const PointCloud& c, const drivers::ActuatedSweepStats&) {
      odometry_.queue_sweep(c, Rigid3d(), sensor_origin_);
    });
    drain(false);
  }

  // One GPIO edge record of the index source. Its kernel edge time is θ = 0, as GpioEdgeStage hands it
  // to VelodyneStage; edges of the other direction than the source's `gpio.edge` are skipped as there.
  // A pulse recorded before a lidar packet is in the model before that packet (file order = receive
  // order), which is what the lockstep replay guarantees cairnd's stages.
  void add_index_record(std::span<const std::byte> bytes) {
    const auto record = drivers::decode_gpio_edge_record(bytes);
    if (!record) {
      ++result_.decode_errors;
      return;
    }
    if (!index_gpio_.selects(record->edge.direction)) return;
    if (angles_.add_index_pulse(record->edge.event_time)) {
      ++result_.index_pulses;
    } else {
      ++result_.index_pulses_rejected;
    }
  }

  void add_imu_bytes(Time receive_time, std::span<const std::byte> bytes) {
    imu_receive_time_ = receive_time;
    parser_.feed(bytes, *this);
    drain(false);
  }

  void add_tracks(Time receive_time, std::span<const std::byte> bytes) {
    const auto sample = tracks_.decode(bytes, receive_time);
    if (!sample) {
      ++result_.decode_errors;
      return;
    }
    if (*sample && odometry_.add_track_encoders(**sample)) ++result_.track_samples;
  }

  Result<void> finish() {
    parser_.finish(*this);
    assembler_.flush(angles_, [this](const PointCloud& c, const drivers::ActuatedSweepStats&) {
      odometry_.queue_sweep(c, Rigid3d(), sensor_origin_);
    });
    drain(true);
    if (slam_ != nullptr) return apply_loop_closure();
    return {};
  }

  Result<void> write_map() {
    if (!map_) return {};
    try {
      std::filesystem::create_directories(options_.map_dir);
      mapping::write_ply_binary(options_.map_dir / "map.ply", *map_);
      const mapping::OccupancySlice slice = mapping::make_occupancy_slice(*map_, slice_);
      if (slice.width > 0) {
        write_occupancy_image(slice, options_.map_dir, "occupancy");
        result_.slice_cells = {slice.width, slice.height};
      }
    } catch (const std::exception& e) {
      return Error{std::string("writing the map: ") + e.what()};
    }
    result_.map_points = map_->size();
    return {};
  }

  RecordingMapper3dResult& result() { return result_; }

  void on_frame(const drivers::XbusFrame& frame) override {
    if (frame.mid != drivers::xbus_mid::kMtData2) return;
    (void)drivers::decode_xsens_mtdata2(frame.payload, message_);
    const std::optional<ImuSample> sample = drivers::to_imu_sample(message_, imu_receive_time_, &sample_time_);
    if (!sample) return;
    if (odometry_.add_imu(*sample)) {
      ++result_.imu_samples;
      // Poses only once the WIO is initialised: before, neither estimator knows the motion.
      if ((options_.poses_at_imu_rate || options_.wheel_inertial_poses) && odometry_.latest()) {
        imu_times_.push_back(sample->receive_time);
      }
    }
  }
  void on_rejection(const drivers::XbusRejection&) override { ++result_.decode_errors; }

 private:
  static SweepOdometryOptions odometry_options(const RecordingMapper3dOptions& o, const SourceOptions& imu) {
    SweepOdometryOptions w;
    w.lio = o.lio;
    w.wio = o.wio;
    w.discrete = o.discrete;
    w.wio.threaded_solver = false;
    w.wio.tracks.T_base_imu = imu.T_base_sensor;
    return w;
  }

  void drain(bool force) {
    odometry_.register_ready(force, [this](const RegisteredSweep& r) { record(r); });
  }

  void record(const RegisteredSweep& r) {
    ++result_.sweeps;
    if (r.result.registered) ++result_.registered_sweeps;
    result_.solve_time_s += r.result.solve_time_s;
    result_.sweep_poses.push_back({r.result.time, r.result.T_local_base});
    const std::size_t sweep = result_.sweep_poses.size() - 1;
    while (!imu_times_.empty() && imu_times_.front() <= r.result.time) {
      if (options_.wheel_inertial_poses) {
        if (const auto wheel_inertial = odometry_.pose_at(imu_times_.front())) {
          result_.wheel_inertial_poses.push_back({imu_times_.front(), *wheel_inertial});
        }
      }
      if (options_.poses_at_imu_rate) {
        if (const auto pose = odometry_.lidar_pose_at(imu_times_.front())) {
          result_.imu_rate_poses.push_back({imu_times_.front(), *pose});
          imu_pose_sweep_.push_back(sweep);
        }
      }
      imu_times_.pop_front();
    }
    if (map_) map_->insert(r.compensated, r.result.T_local_base);
    if (slam_ != nullptr) {
      const bool loaded = skip_through_ && r.result.time <= *skip_through_;
      if (loaded) {
        ++result_.skipped_sweeps;
      } else {
        slam_->add_sweep(r.result.time, r.result.T_local_base, r.compensated.positions(), r.result.inserted_into);
      }
      given_to_back_end_.push_back(!loaded);
      if (chunked_map_) chunked_map_->insert(sweep, r.compensated, r.result.T_local_base);
    }
  }

  // After the last sweep: the final optimisation, then every output moved into its world frame. The
  // back-end's trajectory is the loaded sweeps (at the start) followed by one pose per sweep given to
  // it; a recorded sweep is placed by its own pose there, or (skipped) by the loaded one of its stamp.
  // An IMU-rate pose takes the correction of the sweep that ends at or after it.
  Result<void> apply_loop_closure() {
    const std::vector<Rigid3d> world = slam_->finish();
    const std::vector<Time> stamps = slam_->trajectory_stamps();
    result_.loop_closure = slam_->statistics();
    const auto given = static_cast<std::size_t>(std::count(given_to_back_end_.begin(), given_to_back_end_.end(), true));
    if (world.size() != stamps.size() || world.size() != loaded_stamps_.size() + given) {
      return Error{"the 3D back-end holds " + std::to_string(world.size()) + " poses after finish(), expected " +
                   std::to_string(loaded_stamps_.size()) + " loaded + " + std::to_string(given) + " new sweeps"};
    }
    std::vector<std::optional<Rigid3d>> world_of_sweep(result_.sweep_poses.size());
    std::size_t next_given = loaded_stamps_.size();
    for (std::size_t k = 0; k < world_of_sweep.size(); ++k) {
      if (given_to_back_end_[k]) {
        world_of_sweep[k] = world[next_given++];
        continue;
      }
      const Time t = result_.sweep_poses[k].stamp;
      const auto loaded = std::find(loaded_stamps_.begin(), loaded_stamps_.end(), t);
      if (loaded != loaded_stamps_.end()) {
        world_of_sweep[k] = world[static_cast<std::size_t>(loaded - loaded_stamps_.begin())];
      }
    }
    mapping::Trajectory3d imu_rate;
    imu_rate.reserve(result_.imu_rate_poses.size());
    for (std::size_t i = 0; i < result_.imu_rate_poses.size(); ++i) {
      const std::size_t k = imu_pose_sweep_[i];
      if (!world_of_sweep[k]) {
        ++result_.unplaced_imu_rate_poses;
        continue;
      }
      const Rigid3d correction = *world_of_sweep[k] * result_.sweep_poses[k].T_world_sensor.inverse();
      imu_rate.push_back({result_.imu_rate_poses[i].stamp, correction * result_.imu_rate_poses[i].T_world_sensor});
    }
    result_.imu_rate_poses = std::move(imu_rate);
    result_.sweep_poses.clear();
    for (std::size_t i = 0; i < world.size(); ++i) result_.sweep_poses.push_back({stamps[i], world[i]});
    if (chunked_map_) {
      map_ = std::make_unique<mapping::VoxelPointCloudAccumulator>(
          chunked_map_->assemble([&](std::size_t anchor) { return world_of_sweep.at(anchor); }));
      chunked_map_.reset();
    }
    return {};
  }

  const RecordingMapper3dOptions& options_;
  const SourceOptions& lidar_;
  const bool constant_speed_;  // else the angle comes from index pulses (add_index_record)
  const GpioTransportOptions index_gpio_;
  SweepOdometry odometry_;
  drivers::VelodynePacketDecoder decoder_;
  drivers::VelodyneTimeReconstructor unwrap_;
  DeviceClockModel clock_;
  drivers::ActuatedSweepAssembler assembler_;
  drivers::ActuatorAngleModel angles_;
  std::optional<Time> angle_start_;
  std::vector<drivers::VelodynePoint> points_;
  drivers::XbusFrameParser parser_;
  drivers::XsensSampleTimeUnwrapper sample_time_;
  drivers::XsensMtData2 message_;
  Time imu_receive_time_;
  drivers::TrackEncoderDecoder tracks_;
  Eigen::Vector3d sensor_origin_;
  std::deque<Time> imu_times_;
  std::unique_ptr<mapping::VoxelPointCloudAccumulator> map_;
  std::unique_ptr<mapping::ChunkedPointCloudMap> chunked_map_;  // with loop closure, until finish()
  std::unique_ptr<mapping::GlobalSlam3d> own_slam_;  // made from options.loop_closure without a back_end
  mapping::GlobalSlam3d* slam_ = nullptr;             // the back-end in use, if any
  std::vector<Time> loaded_stamps_;                   // its trajectory_stamps() at the start
  std::optional<Time> skip_through_;                  // sweeps stamped at or before: not given to it
  std::vector<bool> given_to_back_end_;               // per recorded sweep
  std::vector<std::size_t> imu_pose_sweep_;  // sweep covering each imu_rate_poses entry
  mapping::OccupancySliceOptions slice_;
  RecordingMapper3dResult result_;
};

}  // namespace

RecordingMapper3dOptions default_recording_mapper_3d_options(const RobotProfile& profile) {
  RecordingMapper3dOptions o;
  if (const SourceOptions* imu = first_source(profile, is_xsens)) {
    const SweepOdometryOptions from_profile = sweep_odometry_options(profile, *imu);
    o.lio = from_profile.lio;
    o.wio = from_profile.wio;
    o.discrete = from_profile.discrete;
  }
  o.wio.threaded_solver = false;
  if (profile.loop_closure.enabled) o.loop_closure = global_slam_3d_options(profile.loop_closure);
  return o;
}

Result<RecordingMapper3dResult> map_recording_3d(const std::filesystem::path& recording, const RobotProfile& profile,
                                                 const RecordingMapper3dOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  const SourceOptions* lidar = first_source(profile, is_actuated_velodyne);
  const SourceOptions* imu = first_source(profile, is_xsens);
  const SourceOptions* tracks = first_source(profile, is_tracks);
  if (lidar == nullptr) return Error{"profile " + profile.name + " has no Velodyne source on an actuated mount"};
  const std::string& angle_source = lidar->actuated_mount->angle_source;
  if (angle_source != "constant_speed" && angle_source != "gpio_index_pulse") {
    return Error{"actuated mount angle_source " + angle_source +
                 " is not replayed offline yet (only constant_speed and gpio_index_pulse)"};
  }
  const SourceOptions* index = index_source_of(profile, *lidar);
  if (angle_source == "gpio_index_pulse" && (index == nullptr || index->device != DeviceKind::kGpioIndexPulse)) {
    return Error{"profile " + profile.name + ": index_source " + lidar->actuated_mount->index_source +
                 " of the lidar is no gpio_index_pulse source"};
  }
  if (imu == nullptr) return Error{"profile " + profile.name + " has no xsens_mti source"};
  if (tracks == nullptr) return Error{"profile " + profile.name + " has no canopen_track_encoders source"};

  std::unique_ptr<McapReader> reader;
  try {
    reader = std::make_unique<McapReader>(recording);
  } catch (const std::exception& e) {
    return Error{e.what()};
  }
  const RawStreamTable streams(profile);
  std::vector<Role> roles;
  bool have[5] = {false, false, false, false, false};
  for (const McapChannel& c : reader->channels()) {
    if (c.id >= roles.size()) roles.resize(static_cast<std::size_t>(c.id) + 1, Role::kNone);
    const std::optional<std::uint16_t> id = streams.find_by_topic(c.topic);
    if (!id) continue;
    const std::string& source = streams[*id].source_name;
    Role role = Role::kNone;
    if (source == lidar->name) role = Role::kLidar;
    if (source == imu->name) role = Role::kImu;
    if (source == tracks->name) role = Role::kTracks;
    if (index != nullptr && source == index->name) role = Role::kIndex;
    roles[c.id] = role;
    have[static_cast<int>(role)] = true;
  }
  if (!have[static_cast<int>(Role::kLidar)] || !have[static_cast<int>(Role::kImu)] ||
      !have[static_cast<int>(Role::kTracks)]) {
    return Error{recording.string() + " lacks a channel of the lidar, IMU or track source of profile " + profile.name};
  }
  if (index != nullptr && !have[static_cast<int>(Role::kIndex)]) {
    return Error{recording.string() + " lacks the channel of index source " + index->name + " of profile " +
                 profile.name};
  }

  std::unique_ptr<Mapper> mapper;
  try {
    mapper = std::make_unique<Mapper>(*lidar, *imu, *tracks, index, profile, options);
  } catch (const std::exception& e) {
    return Error{std::string("options: ") + e.what()};
  }
  std::optional<Time> first;
  Time last;
  const auto visit = [&](const McapMessageView& m) {
    if (!first) first = m.log_time;
    if (options.duration_limit_s && (m.log_time - *first).to_seconds() > *options.duration_limit_s) return false;
    last = m.log_time;
    switch (m.channel_id < roles.size() ? roles[m.channel_id] : Role::kNone) {
      case Role::kLidar: mapper->add_lidar(m.log_time, m.data); break;
      case Role::kImu: mapper->add_imu_bytes(m.log_time, m.data); break;
      case Role::kTracks: mapper->add_tracks(m.log_time, m.data); break;
      case Role::kIndex: mapper->add_index_record(m.data); break;
      case Role::kNone: break;
    }
    return true;
  };
  const McapReadResult read = reader->has_summary() ? reader->read_messages_indexed(visit) : reader->read_messages(visit);
  if (!read.error.empty() && read.messages == 0) return Error{recording.string() + ": " + read.error};
  if (Result<void> f = mapper->finish(); !f) return f.error();
  if (Result<void> w = mapper->write_map(); !w) return w.error();
  RecordingMapper3dResult result = std::move(mapper->result());
  if (first) result.recording_duration_s = (last - *first).to_seconds();
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace cairn::daemon
