#include "cairn/sim/simulation.h"

#include <stdexcept>

#include "cairn/daemon/raw_recording_writer.h"
#include "cairn/drivers/ouster/ouster_metadata.h"
#include "cairn/sim/dosimeter_simulator.h"
#include "cairn/sim/gpio_index_simulator.h"
#include "cairn/sim/mount_model.h"
#include "cairn/sim/ouster_simulator.h"
#include "cairn/sim/radar_simulator.h"
#include "cairn/sim/track_encoder_simulator.h"
#include "cairn/sim/vlp16_simulator.h"
#include "cairn/sim/xsens_simulator.h"

namespace cairn::sim {

Simulation::Simulation(const Scenario& scenario, const SimulationOptions& options)
    : scenario_(scenario),
      profile_(daemon::load_robot_profile(options.profile.value_or(scenario.profile))),
      streams_(std::make_unique<daemon::RawStreamTable>(profile_)),
      start_(Time::from_seconds(scenario.start_time_s)),
      duration_s_(options.duration_s.value_or(scenario.duration_s)) {
  if (!(duration_s_ > 0.0)) throw std::invalid_argument("simulation duration must be positive");
  const World& world = *scenario.world;
  trajectory_ = std::make_unique<Trajectory>(world, scenario.robot, duration_s_, options.seed);
  drive_encoding_ = drivers::make_canopen_rpdo_command(TrackEncoderSimulator::preset_for(scenario.tracks), 1);
  if (scenario.vlp16.enabled) {
    const auto& src = source(scenario.vlp16.source, daemon::DeviceKind::kVelodyneVlp16);
    Vlp16Streams s;
    s.data = stream_of(src.name, "data");
    s.position = streams_->find_by_topic("/" + src.name + "/position");
    const MountModel mount(src, scenario.vlp16.actuator_phase_deg,
                           {scenario.vlp16.actuator_speed_variation, scenario.vlp16.actuator_speed_variation_period_s});
    devices_.push_back(
        std::make_unique<Vlp16Simulator>(scenario.vlp16, world, *trajectory_, mount, s, start_, duration_s_, options.seed));
    // After the lidar, so the device order of ties (and every constant_speed recording) is unchanged.
    if (src.actuated_mount && src.actuated_mount->angle_source == "gpio_index_pulse") {
      const auto& index = source(src.actuated_mount->index_source, daemon::DeviceKind::kGpioIndexPulse);
      devices_.push_back(std::make_unique<GpioIndexSimulator>(index, mount, stream_of(index.name, "data"), start_,
                                                              duration_s_, scenario.vlp16.index_pulse_jitter_s,
                                                              options.seed));
    }
  }
  if (scenario.ouster.enabled) {
    const auto& src = source(scenario.ouster.source, daemon::DeviceKind::kOuster);
    if (!src.ouster) {
      throw std::runtime_error("scenario '" + scenario_.name + "': ouster source '" + src.name + "' of profile '" +
                               profile_.name + "' has no ouster.metadata_path (the simulator casts its beams)");
    }
    // The decoder's metadata file is the simulator's geometry, so both agree by construction.
    ouster_metadata_path_ = src.ouster->metadata_path;
    const drivers::OusterMetadata metadata = drivers::load_ouster_metadata(ouster_metadata_path_);
    try {
      check_ouster_metadata(metadata, scenario.ouster.mode);
    } catch (const std::exception& e) {
      throw std::runtime_error(ouster_metadata_path_.string() + ": " + e.what());
    }
    devices_.push_back(std::make_unique<OusterSimulator>(scenario.ouster, metadata, world, *trajectory_,
                                                         MountModel(src), stream_of(src.name, "data"), start_,
                                                         duration_s_, options.seed));
    if (!scenario.ouster.imu_source.empty()) {
      const auto& imu = source(scenario.ouster.imu_source, daemon::DeviceKind::kOuster);
      devices_.push_back(std::make_unique<OusterImuSimulator>(metadata, *trajectory_, MountModel(imu),
                                                              stream_of(imu.name, "imu"), start_, duration_s_,
                                                              options.seed));
    }
  }
  if (scenario.imu.enabled) {
    const auto& src = source(scenario.imu.source, daemon::DeviceKind::kXsensMti);
    devices_.push_back(std::make_unique<XsensSimulator>(scenario.imu, *trajectory_, src.T_base_sensor,
                                                        stream_of(src.name, "data"), src.serial.baud_rate, start_,
                                                        duration_s_, options.seed));
  }
  if (scenario.tracks.enabled) {
    const auto& src = source(scenario.tracks.source, daemon::DeviceKind::kCanopenTrackEncoders);
    devices_.push_back(std::make_unique<TrackEncoderSimulator>(scenario.tracks, *trajectory_,
                                                               stream_of(src.name, "data"), start_, duration_s_,
                                                               options.seed));
  }
  if (scenario.radar.enabled) {
    const auto& src = source(scenario.radar.source, daemon::DeviceKind::kTiMmwaveRadar);
    devices_.push_back(std::make_unique<RadarSimulator>(scenario.radar, world, *trajectory_, src.T_base_sensor,
                                                        stream_of(src.name, "data"), src.serial.baud_rate, start_,
                                                        duration_s_, options.seed));
  }
  if (scenario.dosimeter.enabled) {
    const auto& src = source(scenario.dosimeter.source, daemon::DeviceKind::kSafecastBgeigie);
    devices_.push_back(std::make_unique<DosimeterSimulator>(scenario.dosimeter, world, *trajectory_,
                                                            src.T_base_sensor, stream_of(src.name, "data"),
                                                            src.serial.baud_rate, start_, duration_s_, options.seed));
  }
}

Simulation::~Simulation() = default;

const daemon::SourceOptions& Simulation::source(const std::string& name, daemon::DeviceKind kind) const {
  const daemon::SourceOptions* s = profile_.find_source(name);
  if (!s) {
    throw std::runtime_error("scenario '" + scenario_.name + "': profile '" + profile_.name + "' has no source '" +
                             name + "'");
  }
  if (s->device != kind) {
    throw std::runtime_error("scenario '" + scenario_.name + "': source '" + name + "' of profile '" + profile_.name +
                             "' is a " + daemon::to_string(s->device) + ", expected " + daemon::to_string(kind));
  }
  return *s;
}

std::uint16_t Simulation::stream_of(const std::string& source_name, const std::string& stream_name) const {
  const auto id = streams_->find_by_topic("/" + source_name + "/" + stream_name);
  if (!id) {
    throw std::runtime_error("profile '" + profile_.name + "': source '" + source_name + "' has no stream '" +
                             stream_name + "'");
  }
  return *id;
}

std::vector<std::string> Simulation::device_names() const {
  std::vector<std::string> names;
  for (const auto& d : devices_) names.push_back(d->name());
  return names;
}

RunStats Simulation::run(const EmitFn& emit, const std::atomic<bool>* stop) {
  if (ran_) throw std::logic_error("Simulation::run called twice");
  ran_ = true;
  RunStats stats;
  stats.messages_per_stream.assign(streams_->streams().size(), 0);
  const EmitFn counted = [&](Time t, std::uint16_t stream, std::span<const std::byte> bytes) {
    ++stats.messages;
    stats.bytes += bytes.size();
    ++stats.messages_per_stream[stream];
    emit(t, stream, bytes);
  };
  for (;;) {
    if (stop && stop->load(std::memory_order_relaxed)) break;
    DeviceSimulator* next = nullptr;
    Time best = Time::max();
    for (const auto& d : devices_) {
      const Time t = d->next_time();
      if (t < best) {
        best = t;
        next = d.get();
      }
    }
    if (!next) break;
    if (commanded()) trajectory_->extend_to((best - start_).to_seconds() + kLookaheadS);
    next->emit_next(counted);
  }
  return stats;
}

void Simulation::on_can_frame(Time sim_time, const drivers::CanFrame& frame) {
  if (!commanded()) return;
  const auto command = drivers::decode_track_command_frame(drive_encoding_, frame);
  if (!command) {
    ++rejected_drive_frames_;
    return;
  }
  const double t_s = (sim_time - start_).to_seconds();
  if (command->left_m_s) trajectory_->push_command({t_s, true, *command->left_m_s});
  if (command->right_m_s) trajectory_->push_command({t_s, false, *command->right_m_s});
}

RunStats Simulation::record(const std::filesystem::path& path) {
  daemon::RawRecordingWriter writer(path, profile_, *streams_, true);
  RunStats stats = run([&](Time t, std::uint16_t stream, std::span<const std::byte> bytes) {
    writer.write(stream, t, bytes);
  });
  writer.close();
  return stats;
}

}  // namespace cairn::sim
