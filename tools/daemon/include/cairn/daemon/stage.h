#pragma once
// A pipeline stage: one thread that pops handles from its input queues, processes them and pushes
// results downstream. StageThread owns the thread and the loop; a Stage only says how to do one unit
// of work. Shutdown is upstream-first: once every producer feeding a stage has exited, the lead calls
// close_inputs(); the stage then drains what is queued, calls finish() and exits.

#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "cairn/core/time.h"
#include "cairn/core/wake_signal.h"
#include "cairn/daemon/stage_metrics.h"

namespace cairn::daemon {

class Stage {
 public:
  virtual ~Stage() = default;
  // Processes at most a small batch; returns true if it did any work. Never blocks for long.
  virtual bool poll_once(StageMetrics& metrics) = 0;
  // Called when idle, at most every few milliseconds (e.g. the recorder closes old chunks here).
  virtual void on_idle(Time /*now*/) {}
  // Called once after the inputs were closed and drained, on the stage thread.
  virtual void finish() {}
};

// Test and diagnosis hook: makes one named stage stop beating (but still honour shutdown) after a delay,
// which is what a deadlocked or livelocked stage looks like to the watchdog.
struct StallInjection {
  std::string stage_name;
  Duration after;
};

class StageThread {
 public:
  // The stage is attached with set_stage() before start(): its input queues need this thread's wake
  // signal, and the stage needs its queues.
  StageThread(std::string name, int realtime_priority);
  ~StageThread();
  StageThread(const StageThread&) = delete;
  StageThread& operator=(const StageThread&) = delete;

  WakeSignal& wake_signal() { return signal_; }
  StageMetrics& metrics() { return metrics_; }
  Stage& stage() { return *stage_; }

  void set_stage(std::unique_ptr<Stage> stage) { stage_ = std::move(stage); }
  void start(const StallInjection* stall);
  void close_inputs();
  void join();
  // Realtime priority was requested and refused (reported once by the lead).
  bool realtime_refused() const { return realtime_refused_.load(); }

 private:
  void run(const StallInjection* stall);

  WakeSignal signal_;
  StageMetrics metrics_;
  std::unique_ptr<Stage> stage_;
  int realtime_priority_;
  std::atomic<bool> inputs_closed_{false};
  std::atomic<bool> realtime_refused_{false};
  std::thread thread_;
};

}  // namespace cairn::daemon
