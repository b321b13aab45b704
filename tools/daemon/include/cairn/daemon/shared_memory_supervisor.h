#pragma once
// Decides whether cairnd's Cyclone participant may use iceoryx shared memory, and supervises the RouDi
// (iceoryx's broker, `iox-roudi`) it starts for that.
//
// Cyclone 0.10 with <SharedMemory><Enable>true</Enable> blocks forever in dds_create_participant when no
// RouDi runs (dds.md pitfall 13), so the constructor never creates a DDS entity in this process:
//  1. A RouDi already running on this host (running_roudi_pid()) is used as it is and never signalled.
//  2. Otherwise `roudi_command` is started: words split on blanks (no shell, no quoting), the program
//     looked up on PATH unless it contains '/', in its own process group (a terminal's Ctrl-C does not
//     reach it), stdout and stderr to this process's stderr, all signals unblocked.
//  3. Either way `probe` runs in a forked child (it should create a participant with shared memory and
//     return true); the child is SIGKILLed at the deadline, and retried every probe_retry when it fails
//     earlier. Shared memory is usable only if a probe succeeded within start_timeout.
// When it is not usable, description() says why (program not found or not executable, exited, not
// ready within the timeout) and a RouDi started here is stopped again; the caller falls back to UDP only.
// A probe that exits without deregistering makes RouDi log "Application ... not responding --> removing
// it" about 1.5 s later; that is expected. The constructor returns
// within start_timeout + stop_grace + a few ms and leaves no child behind except a RouDi it uses.
//
// Stopping (destructor): SIGTERM to the RouDi started here, then up to stop_grace for it to exit. A RouDi
// SIGTERMs every process still registered with it and waits (up to 45 s) for them to exit, and Cyclone
// only deregisters a process when it exits; so with shared memory in use the RouDi exits just after this
// process does (measured), and is never SIGKILLed (that would leave its ~216 MB in /dev/shm). Because of
// that SIGTERM, destroy the supervisor with SIGTERM blocked in every thread (cairnd blocks SIGINT and
// SIGTERM). A RouDi that never became ready is SIGKILLed after stop_grace. The RouDi also gets SIGTERM
// when the thread that constructed the supervisor exits (PR_SET_PDEATHSIG), so construct it on a thread
// that outlives the participant (cairnd: the main thread).
//
// The probe forks this process: construct the supervisor before this process has created any DDS
// entity, so the child does not inherit a half-copied Cyclone.
//
// Thread-safety: construct and destroy on one thread; poll() from one thread at a time.

#include <sys/types.h>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cairn/core/time.h"

namespace cairn::daemon {

// iceoryx 2.0's RouDi holds an exclusive flock on this file while it runs (IOX_LOCK_FILE_PATH_PREFIX /tmp/).
inline constexpr const char* kRouDiLockFile = "/tmp/iox-unique-roudi.lock";

struct SharedMemorySupervisorOptions {
  std::string roudi_command = "iox-roudi";             // program and arguments, started if no RouDi runs
  Duration start_timeout = Duration::seconds(5.0);     // RouDi start plus a successful probe
  Duration stop_grace = Duration::seconds(1.0);        // wait for a stopped RouDi to exit
  Duration probe_retry = Duration::milliseconds(100);  // pause after a probe that failed before the deadline
  std::filesystem::path roudi_lock_file = kRouDiLockFile;  // tests point it elsewhere
};

// Runs in a forked child; true when a participant with shared memory could be created. May block.
using SharedMemoryProbe = std::function<bool()>;

// The blank-separated words of `command` (spaces and tabs; no quoting); empty when there are none.
std::vector<std::string> split_command_line(std::string_view command);

// `program` itself if it contains '/', else the first directory of `path_env` (colon-separated, like
// PATH) holding an executable regular file of that name; nullopt when there is none.
std::optional<std::filesystem::path> find_program(const std::string& program, std::string_view path_env);

// The process holding an flock on `lock_file` (RouDi's: a RouDi runs on this host), or nullopt. Reads
// /proc/locks: never blocks, takes no lock, so it cannot make a starting RouDi fail.
std::optional<pid_t> running_roudi_pid(const std::filesystem::path& lock_file = kRouDiLockFile);

class SharedMemorySupervisor {
 public:
  SharedMemorySupervisor(const SharedMemorySupervisorOptions& options, const SharedMemoryProbe& probe);
  ~SharedMemorySupervisor();
  SharedMemorySupervisor(const SharedMemorySupervisor&) = delete;
  SharedMemorySupervisor& operator=(const SharedMemorySupervisor&) = delete;

  bool usable() const { return usable_; }
  // How shared memory is provided ("iox-roudi started by cairnd, pid 123, ready after 1.1 s") or why
  // it is not ("iox-roudi not ready within 5 s").
  const std::string& description() const { return description_; }
  // The RouDi started here while it has not been reaped; nullopt when none was started or it exited.
  std::optional<pid_t> started_roudi_pid() const { return roudi_pid_; }

  // Reaps the RouDi started here if it exited while in use (never blocks) and logs an error the first
  // time. Returns false once that happened; true otherwise (also when no RouDi was started here).
  bool poll();

 private:
  bool start_roudi(const SharedMemorySupervisorOptions& options);
  void stop_roudi(Duration grace);
  bool reap_roudi(int flags);  // true when the RouDi exited (and was reaped)

  bool usable_ = false;
  std::string description_;
  std::string roudi_name_;
  std::optional<pid_t> roudi_pid_;
  int roudi_status_ = 0;
  bool roudi_lost_ = false;  // it exited while shared memory was in use
  Duration stop_grace_;
};

}  // namespace cairn::daemon
