#pragma once
// Real-time scheduling for the calling thread and memory locking for the process. Under the cairnd
// unit (LimitRTPRIO / CAP_SYS_NICE, LimitMEMLOCK / CAP_IPC_LOCK) these succeed; started by hand they
// are usually refused with EPERM, which is not an error: the daemon runs, with worse latency, and says
// so ONCE. Threads record their outcome in a RealtimeRequestOutcome; the supervisor logs warning().

#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cairn::daemon {

// Names the calling thread (pthread_setname_np; truncated to the kernel's 15 characters), then
// switches it to SCHED_FIFO at `priority`. Returns false when the kernel refused (EPERM: no
// RLIMIT_RTPRIO / CAP_SYS_NICE, or any other failure); the thread then keeps its policy. Throws
// std::invalid_argument when `priority` is outside sched_get_priority_min/max(SCHED_FIFO) (1…99).
bool request_realtime_priority(int priority, std::string_view thread_name);

// pthread_setname_np on the calling thread, truncated to 15 characters. Best effort.
void set_thread_name(std::string_view thread_name);

// Collects the outcome of every thread's request so one warning can name all refused threads.
// Thread-safe.
class RealtimeRequestOutcome {
 public:
  // request_realtime_priority() plus record(); returns its result.
  bool request(int priority, std::string_view thread_name);
  void record(std::string_view thread_name, int priority, bool granted);

  std::size_t granted_count() const;
  std::vector<std::string> refused_threads() const;
  // nullopt when nothing was refused; otherwise one line naming every refused thread and the fix.
  std::optional<std::string> warning() const;

 private:
  struct Entry {
    std::string thread;
    int priority;
    bool granted;
  };
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
};

enum class MemoryLock {
  kLocked,         // every page resident now and later (MCL_FUTURE)
  kLockedOnFault,  // like kLocked, but pages are locked when first touched instead of prefaulted
  kNotLocked,      // refused (RLIMIT_MEMLOCK below the mapped size and no CAP_IPC_LOCK); see error_number
};

struct MemoryLockOutcome {
  MemoryLock state = MemoryLock::kNotLocked;
  int error_number = 0;  // errno of the last failed attempt
};

// Locks the process's memory against paging (a major page fault on a RT thread costs milliseconds).
// `on_fault` (MCL_ONFAULT) avoids prefaulting large reservations (thread stacks, pools) at the cost of a
// first-touch minor fault. The fallback when refused is to run unlocked: mlockall(MCL_FUTURE) alone would
// make later allocations fail once RLIMIT_MEMLOCK is reached, which is worse than paging. Never throws;
// the caller logs kNotLocked once.
MemoryLockOutcome lock_process_memory(bool on_fault = false);

const char* to_string(MemoryLock state);

}  // namespace cairn::daemon
