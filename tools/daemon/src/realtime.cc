#include "cairn/daemon/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <stdexcept>

namespace cairn::daemon {

void set_thread_name(std::string_view thread_name) {
  char name[16] = {};  // the kernel's TASK_COMM_LEN, including the NUL
  const std::size_t n = thread_name.size() < sizeof(name) - 1 ? thread_name.size() : sizeof(name) - 1;
  thread_name.copy(name, n);
  ::pthread_setname_np(::pthread_self(), name);
}

bool request_realtime_priority(int priority, std::string_view thread_name) {
  const int low = ::sched_get_priority_min(SCHED_FIFO);
  const int high = ::sched_get_priority_max(SCHED_FIFO);
  if (priority < low || priority > high) {
    throw std::invalid_argument("thread '" + std::string(thread_name) + "': real-time priority " +
                                std::to_string(priority) + " outside SCHED_FIFO range " + std::to_string(low) +
                                "…" + std::to_string(high));
  }
  set_thread_name(thread_name);
  sched_param param{};
  param.sched_priority = priority;
  return ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &param) == 0;
}

bool RealtimeRequestOutcome::request(int priority, std::string_view thread_name) {
  const bool granted = request_realtime_priority(priority, thread_name);
  record(thread_name, priority, granted);
  return granted;
}

void RealtimeRequestOutcome::record(std::string_view thread_name, int priority, bool granted) {
  std::lock_guard lock(mutex_);
  entries_.push_back(Entry{std::string(thread_name), priority, granted});
}

std::size_t RealtimeRequestOutcome::granted_count() const {
  std::lock_guard lock(mutex_);
  std::size_t n = 0;
  for (const Entry& e : entries_) n += e.granted ? 1 : 0;
  return n;
}

std::vector<std::string> RealtimeRequestOutcome::refused_threads() const {
  std::lock_guard lock(mutex_);
  std::vector<std::string> out;
  for (const Entry& e : entries_) {
    if (!e.granted) out.push_back(e.thread);
  }
  return out;
}

std::optional<std::string> RealtimeRequestOutcome::warning() const {
  std::lock_guard lock(mutex_);
  std::string names;
  std::size_t refused = 0;
  for (const Entry& e : entries_) {
    if (e.granted) continue;
    ++refused;
    names += (names.empty() ? "" : ", ") + e.thread + " (" + std::to_string(e.priority) + ")";
  }
  if (refused == 0) return std::nullopt;
  return "real-time priority (SCHED_FIFO) refused for " + std::to_string(refused) + " of " +
         std::to_string(entries_.size()) + " threads: " + names +
         "; they run as normal threads. Grant it with LimitRTPRIO= or CAP_SYS_NICE (see systemd/cairnd.service)";
}

MemoryLockOutcome lock_process_memory(bool on_fault) {
  MemoryLockOutcome outcome;
  const int flags = MCL_CURRENT | MCL_FUTURE | (on_fault ? MCL_ONFAULT : 0);
  if (::mlockall(flags) == 0) {
    outcome.state = on_fault ? MemoryLock::kLockedOnFault : MemoryLock::kLocked;
    return outcome;
  }
  outcome.error_number = errno;
  return outcome;
}

const char* to_string(MemoryLock state) {
  switch (state) {
    case MemoryLock::kLocked: return "locked";
    case MemoryLock::kLockedOnFault: return "locked on fault";
    case MemoryLock::kNotLocked: return "not locked";
  }
  return "unknown";
}

}  // namespace cairn::daemon
