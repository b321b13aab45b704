#include "cairn/daemon/stage.h"

#include <chrono>

#include "cairn/daemon/realtime.h"

namespace cairn::daemon {
namespace {
// Idle sleep bound: short enough for heartbeats and shutdown, long enough to cost nothing.
constexpr Duration kIdleWait = Duration::milliseconds(20);
}  // namespace

StageThread::StageThread(std::string name, int realtime_priority)
    : metrics_(std::move(name)), realtime_priority_(realtime_priority) {}

StageThread::~StageThread() {
  close_inputs();
  join();
}

void StageThread::start(const StallInjection* stall) {
  metrics_.beat(monotonic_now());
  metrics_.running.store(true);
  thread_ = std::thread([this, stall] { run(stall); });
}

void StageThread::close_inputs() {
  inputs_closed_.store(true, std::memory_order_release);
  signal_.notify();
}

void StageThread::join() {
  if (thread_.joinable()) thread_.join();
}

void StageThread::run(const StallInjection* stall) {
  if (realtime_priority_ > 0 && !request_realtime_priority(realtime_priority_, metrics_.name)) {
    realtime_refused_.store(true);
  } else {
    set_thread_name(metrics_.name);
  }
  const Time started = monotonic_now();
  const bool may_stall = stall != nullptr && stall->stage_name == metrics_.name;
  Time last_idle_call = started;
  while (true) {
    const Time now = monotonic_now();
    if (may_stall && now - started >= stall->after) {
      // Injected stall: no heartbeat, no work; only shutdown ends it.
      while (!inputs_closed_.load(std::memory_order_acquire)) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      break;
    }
    metrics_.beat(now);
    const std::uint32_t epoch = signal_.epoch();
    const bool closed = inputs_closed_.load(std::memory_order_acquire);
    bool worked = false;
    // Bounded burst so heartbeats and idle work keep their cadence under load.
    for (int i = 0; i < 64 && stage_->poll_once(metrics_); ++i) worked = true;
    if (worked) {
      if (now - last_idle_call >= kIdleWait) {
        stage_->on_idle(now);
        last_idle_call = now;
      }
      continue;
    }
    if (closed) break;  // inputs closed before this empty poll: everything queued has been handled
    stage_->on_idle(now);
    last_idle_call = now;
    signal_.wait_for(epoch, kIdleWait);
  }
  stage_->finish();
  metrics_.running.store(false);
}

}  // namespace cairn::daemon
