#include "cairn/daemon/measurement_sink.h"

namespace cairn::daemon {

struct MeasurementSink::Input {
  Input(std::string n, std::string k) : name(std::move(n)), kind(std::move(k)) {}
  virtual ~Input() = default;
  virtual bool poll() = 0;

  void count(Time time, bool device_clock, Time receive_time) {
    samples.fetch_add(1, std::memory_order_relaxed);
    if (device_clock) device_samples.fetch_add(1, std::memory_order_relaxed);
    if (first_ns.load(std::memory_order_relaxed) == INT64_MIN) first_ns.store(time.ns(), std::memory_order_relaxed);
    last_ns.store(time.ns(), std::memory_order_relaxed);
    last_receive_ns.store(receive_time.ns(), std::memory_order_relaxed);
  }

  const std::string name;
  const std::string kind;
  std::atomic<std::uint64_t> samples{0};
  std::atomic<std::uint64_t> device_samples{0};
  std::atomic<std::int64_t> first_ns{INT64_MIN};
  std::atomic<std::int64_t> last_ns{INT64_MIN};
  std::atomic<std::int64_t> last_receive_ns{INT64_MIN};
};

template <typename T>
struct MeasurementSink::TypedInput final : Input {
  using Handler = std::function<void(const std::string&, const Stamped<T>&)>;
  TypedInput(std::string n, std::string k, MeasurementQueue<Stamped<T>>& q, const Handler& h)
      : Input(std::move(n), std::move(k)), queue(q), handler(h) {}

  bool poll() override {
    return queue.consume([this](const Stamped<T>& m) {
      latest = m;
      count(m.time, m.from_device_clock, m.value.receive_time);
      if (handler) handler(name, m);
    });
  }

  MeasurementQueue<Stamped<T>>& queue;
  const Handler& handler;  // the sink's member, attached before start
  std::optional<Stamped<T>> latest;
};

MeasurementSink::MeasurementSink() = default;
MeasurementSink::~MeasurementSink() = default;

void MeasurementSink::add_imu(std::string name, MeasurementQueue<Stamped<ImuSample>>& queue) {
  inputs_.push_back(std::make_unique<TypedInput<ImuSample>>(std::move(name), "imu", queue, imu_handler_));
}
void MeasurementSink::add_track_encoders(std::string name, MeasurementQueue<Stamped<TrackEncoderSample>>& queue) {
  inputs_.push_back(
      std::make_unique<TypedInput<TrackEncoderSample>>(std::move(name), "track_encoders", queue, track_handler_));
}
void MeasurementSink::add_radar(std::string name, MeasurementQueue<Stamped<RadarDetections>>& queue) {
  inputs_.push_back(std::make_unique<TypedInput<RadarDetections>>(std::move(name), "radar", queue, radar_handler_));
}

void MeasurementSink::on_imu(std::function<void(const std::string&, const Stamped<ImuSample>&)> handler) {
  imu_handler_ = std::move(handler);
}
void MeasurementSink::on_track_encoders(
    std::function<void(const std::string&, const Stamped<TrackEncoderSample>&)> handler) {
  track_handler_ = std::move(handler);
}
void MeasurementSink::on_radar(std::function<void(const std::string&, const Stamped<RadarDetections>&)> handler) {
  radar_handler_ = std::move(handler);
}

bool MeasurementSink::poll_once(StageMetrics& metrics) {
  // Round robin: one element from the next input that has one.
  for (std::size_t k = 0; k < inputs_.size(); ++k) {
    Input& input = *inputs_[next_];
    next_ = (next_ + 1) % inputs_.size();
    if (input.poll()) {
      metrics.processed.fetch_add(1, std::memory_order_relaxed);
      return true;
    }
  }
  return false;
}

std::vector<MeasurementStreamStats> MeasurementSink::stats() const {
  std::vector<MeasurementStreamStats> out;
  for (const auto& input : inputs_) {
    MeasurementStreamStats s;
    s.name = input->name;
    s.kind = input->kind;
    s.samples = input->samples.load(std::memory_order_relaxed);
    s.device_clock_samples = input->device_samples.load(std::memory_order_relaxed);
    s.first_time = Time::from_ns(input->first_ns.load(std::memory_order_relaxed));
    s.last_time = Time::from_ns(input->last_ns.load(std::memory_order_relaxed));
    s.last_receive_time = Time::from_ns(input->last_receive_ns.load(std::memory_order_relaxed));
    out.push_back(std::move(s));
  }
  return out;
}

template <typename T>
const Stamped<T>* MeasurementSink::latest(const std::string& name) const {
  for (const auto& input : inputs_) {
    if (input->name != name) continue;
    if (const auto* typed = dynamic_cast<const TypedInput<T>*>(input.get())) return typed->latest ? &*typed->latest : nullptr;
  }
  return nullptr;
}

const Stamped<ImuSample>* MeasurementSink::latest_imu(const std::string& name) const { return latest<ImuSample>(name); }
const Stamped<TrackEncoderSample>* MeasurementSink::latest_track_encoders(const std::string& name) const {
  return latest<TrackEncoderSample>(name);
}
const Stamped<RadarDetections>* MeasurementSink::latest_radar(const std::string& name) const {
  return latest<RadarDetections>(name);
}

}  // namespace cairn::daemon
