#pragma once
// The consumer of decoded non-lidar measurements until odometry exists (estimation issue): one stage
// thread that drains every measurement queue (IMU, track encoders, radar), keeps the latest value and
// counters per stream, and calls the handlers attached for that stream. The odometry work attaches its
// input here (or replaces this stage) without touching the decoder stages.
//
// Threading: add_*() and on_*() before the stage thread starts; stats() from any thread (atomics);
// latest_*() only on the stage thread (handlers) or after it was joined.

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cairn/core/measurements.h"
#include "cairn/daemon/measurement_queue.h"
#include "cairn/daemon/stage.h"

namespace cairn::daemon {

struct MeasurementStreamStats {
  std::string name;     // source name
  std::string kind;     // "imu", "track_encoders", "radar"
  std::uint64_t samples = 0;
  std::uint64_t device_clock_samples = 0;  // stamped through the device clock model
  Time first_time = Time::min();           // host time of the first and the latest measurement
  Time last_time = Time::min();
  Time last_receive_time = Time::min();
};

class MeasurementSink : public Stage {
 public:
  MeasurementSink();
  ~MeasurementSink() override;

  void add_imu(std::string name, MeasurementQueue<Stamped<ImuSample>>& queue);
  void add_track_encoders(std::string name, MeasurementQueue<Stamped<TrackEncoderSample>>& queue);
  void add_radar(std::string name, MeasurementQueue<Stamped<RadarDetections>>& queue);

  // Handlers run on the sink thread for every measurement of every stream of that kind.
  void on_imu(std::function<void(const std::string&, const Stamped<ImuSample>&)> handler);
  void on_track_encoders(std::function<void(const std::string&, const Stamped<TrackEncoderSample>&)> handler);
  void on_radar(std::function<void(const std::string&, const Stamped<RadarDetections>&)> handler);

  bool poll_once(StageMetrics& metrics) override;

  std::vector<MeasurementStreamStats> stats() const;
  const Stamped<ImuSample>* latest_imu(const std::string& name) const;
  const Stamped<TrackEncoderSample>* latest_track_encoders(const std::string& name) const;
  const Stamped<RadarDetections>* latest_radar(const std::string& name) const;

 private:
  struct Input;
  template <typename T>
  struct TypedInput;
  template <typename T>
  const Stamped<T>* latest(const std::string& name) const;
  std::vector<std::unique_ptr<Input>> inputs_;
  std::size_t next_ = 0;
  std::function<void(const std::string&, const Stamped<ImuSample>&)> imu_handler_;
  std::function<void(const std::string&, const Stamped<TrackEncoderSample>&)> track_handler_;
  std::function<void(const std::string&, const Stamped<RadarDetections>&)> radar_handler_;
};

}  // namespace cairn::daemon
