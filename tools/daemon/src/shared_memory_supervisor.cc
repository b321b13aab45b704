#include "cairn/daemon/shared_memory_supervisor.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include <fmt/format.h>

#include "cairn/core/logging.h"

namespace cairn::daemon {
namespace {

constexpr Duration kPollStep = Duration::milliseconds(10);

void sleep_for(Duration d) { std::this_thread::sleep_for(std::chrono::nanoseconds(d.ns())); }

std::string exit_text(int status) {
  if (WIFEXITED(status)) return fmt::format("exited with status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("was killed by signal {}", WTERMSIG(status));
  return "stopped";
}

using AliveCheck = std::function<bool(std::string&)>;  // false (and why) when waiting is pointless

// The probe in a child: true when it returned true before `deadline` while `alive`; the child is killed
// otherwise. `why` gets the reason of a failure.
bool run_probe(const SharedMemoryProbe& probe, Time deadline, const AliveCheck& alive, std::string& why) {
  std::fflush(nullptr);  // the child must not write the parent's buffered output again
  const pid_t parent = getpid();
  const pid_t child = fork();
  if (child < 0) {
    why = fmt::format("cannot fork the shared-memory probe: {}", std::strerror(errno));
    return false;
  }
  if (child == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(3);
    const int null = open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (null >= 0) dup2(null, STDOUT_FILENO);  // iceoryx prints "RouDi not found - waiting ..." there
    bool ok = false;
    try {
      ok = probe();
    } catch (...) {
      ok = false;
    }
    _exit(ok ? 0 : 1);  // no atexit handlers or static destructors of the parent's objects
  }
  int status = 0;
  while (true) {
    const pid_t r = waitpid(child, &status, WNOHANG);
    if (r == child) break;
    if (r < 0 && errno != EINTR) {
      why = fmt::format("cannot wait for the shared-memory probe: {}", std::strerror(errno));
      return false;
    }
    const bool late = monotonic_now() >= deadline;
    if (late || !alive(why)) {
      kill(child, SIGKILL);
      while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
      }
      if (late) why = "the shared-memory probe (a Cyclone participant with SharedMemory enabled) did not finish";
      return false;
    }
    sleep_for(kPollStep);
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return true;
  why = "the shared-memory probe " + exit_text(status);
  return false;
}

// Polls the probe until it succeeds, `alive` returns false (with `why` set) or `deadline` passes.
bool probe_until(const SharedMemoryProbe& probe, Time deadline, Duration retry, const AliveCheck& alive,
                 std::string& why) {
  while (true) {
    if (!alive(why)) return false;
    if (run_probe(probe, deadline, alive, why)) return true;
    if (!alive(why)) return false;
    if (monotonic_now() + retry >= deadline) return false;
    sleep_for(retry);
  }
}

}  // namespace

std::vector<std::string> split_command_line(std::string_view command) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < command.size()) {
    const std::size_t start = command.find_first_not_of(" \t", i);
    if (start == std::string_view::npos) break;
    const std::size_t end = std::min(command.find_first_of(" \t", start), command.size());
    words.emplace_back(command.substr(start, end - start));
    i = end;
  }
  return words;
}

std::optional<std::filesystem::path> find_program(const std::string& program, std::string_view path_env) {
  const auto executable = [](const std::filesystem::path& p) {
    struct stat st {};
    return stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(p.c_str(), X_OK) == 0;
  };
  if (program.empty()) return std::nullopt;
  if (program.find('/') != std::string::npos) {
    if (executable(program)) return std::filesystem::path(program);
    return std::nullopt;
  }
  std::size_t i = 0;
  while (i <= path_env.size()) {
    std::size_t end = path_env.find(':', i);
    if (end == std::string_view::npos) end = path_env.size();
    const std::string_view dir = path_env.substr(i, end - i);
    const std::filesystem::path candidate = std::filesystem::path(dir.empty() ? "." : std::string(dir)) / program;
    if (executable(candidate)) return candidate;
    i = end + 1;
  }
  return std::nullopt;
}

std::optional<pid_t> running_roudi_pid(const std::filesystem::path& lock_file) {
  struct stat st {};
  if (stat(lock_file.c_str(), &st) != 0) return std::nullopt;
  // /proc/locks lines: "1: FLOCK  ADVISORY  WRITE 17146 fe:00:10953801 0 EOF" (pid, then
  // major:minor:inode in hex:hex:decimal).
  std::ifstream locks("/proc/locks");
  std::string line;
  const std::string file_id = fmt::format("{:02x}:{:02x}:{}", major(st.st_dev), minor(st.st_dev), st.st_ino);
  while (std::getline(locks, line)) {
    std::istringstream fields(line);
    std::string id, kind, mode, access_kind, pid_text, device_inode;
    if (!(fields >> id >> kind)) continue;
    if (kind == "->") fields >> kind;  // a waiter: "1: -> FLOCK ..."
    if (!(fields >> mode >> access_kind >> pid_text >> device_inode)) continue;
    if (kind != "FLOCK" || device_inode != file_id) continue;
    try {
      return static_cast<pid_t>(std::stol(pid_text));
    } catch (const std::exception&) {
      continue;
    }
  }
  return std::nullopt;
}

SharedMemorySupervisor::SharedMemorySupervisor(const SharedMemorySupervisorOptions& options,
                                               const SharedMemoryProbe& probe)
    : stop_grace_(options.stop_grace) {
  const Time started = monotonic_now();
  const Time deadline = started + options.start_timeout;
  if (const std::optional<pid_t> running = running_roudi_pid(options.roudi_lock_file)) {
    std::string why;
    usable_ = probe_until(probe, deadline, options.probe_retry, [](std::string&) { return true; }, why);
    description_ = usable_ ? fmt::format("the RouDi already running (pid {})", *running)
                           : fmt::format("a RouDi runs (pid {}) but {} within {:.3g} s", *running, why,
                                         options.start_timeout.to_seconds());
    return;
  }
  if (!start_roudi(options)) return;
  std::string why;
  usable_ = probe_until(probe, deadline, options.probe_retry,
                        [this](std::string& reason) {
                          if (!reap_roudi(WNOHANG)) return true;
                          reason = fmt::format("{} {} before it was ready", roudi_name_, exit_text(roudi_status_));
                          return false;
                        },
                        why);
  if (usable_) {
    description_ = fmt::format("{} started by cairnd (pid {}), ready after {:.2f} s", roudi_name_, *roudi_pid_,
                               (monotonic_now() - started).to_seconds());
    return;
  }
  if (roudi_pid_) {
    description_ = fmt::format("{} (pid {}) not ready within {:.3g} s: {}", roudi_name_, *roudi_pid_,
                               options.start_timeout.to_seconds(), why);
    stop_roudi(options.stop_grace);
  } else {
    description_ = why;
  }
}

SharedMemorySupervisor::~SharedMemorySupervisor() { stop_roudi(stop_grace_); }

bool SharedMemorySupervisor::start_roudi(const SharedMemorySupervisorOptions& options) {
  const std::vector<std::string> words = split_command_line(options.roudi_command);
  if (words.empty()) {
    description_ = "dds.roudi_command is empty";
    return false;
  }
  roudi_name_ = words.front();
  const char* path_env = std::getenv("PATH");
  const std::optional<std::filesystem::path> program = find_program(words.front(), path_env ? path_env : "");
  if (!program) {
    description_ = fmt::format("{} not found{} (Debian package iceoryx)", words.front(),
                               words.front().find('/') == std::string::npos ? " on PATH" : "");
    return false;
  }
  // Everything the child needs is made before fork: it only calls async-signal-safe functions.
  std::vector<std::string> args = words;
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string program_path = program->string();
  int exec_error[2];
  if (pipe2(exec_error, O_CLOEXEC) != 0) {
    description_ = fmt::format("cannot start {}: pipe: {}", roudi_name_, std::strerror(errno));
    return false;
  }
  std::fflush(nullptr);
  const pid_t parent = getpid();
  const pid_t child = fork();
  if (child < 0) {
    close(exec_error[0]);
    close(exec_error[1]);
    description_ = fmt::format("cannot start {}: fork: {}", roudi_name_, std::strerror(errno));
    return false;
  }
  if (child == 0) {
    close(exec_error[0]);
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);  // cairnd blocks SIGTERM; exec would keep the mask
    signal(SIGTERM, SIG_DFL);
    signal(SIGINT, SIG_DFL);
    dup2(STDERR_FILENO, STDOUT_FILENO);
    execv(program_path.c_str(), argv.data());
    const int e = errno;
    (void)!write(exec_error[1], &e, sizeof e);
    _exit(127);
  }
  close(exec_error[1]);
  roudi_pid_ = child;
  int e = 0;
  ssize_t n;
  while ((n = read(exec_error[0], &e, sizeof e)) < 0 && errno == EINTR) {
  }
  close(exec_error[0]);
  if (n == static_cast<ssize_t>(sizeof e)) {
    reap_roudi(0);
    description_ = fmt::format("cannot run {}: {}", program_path, std::strerror(e));
    return false;
  }
  logger("dds")->info("started {} (pid {}) for iceoryx shared memory", program_path, child);
  return true;
}

bool SharedMemorySupervisor::reap_roudi(int flags) {
  if (!roudi_pid_) return true;
  int status = 0;
  pid_t r;
  while ((r = waitpid(*roudi_pid_, &status, flags)) < 0 && errno == EINTR) {
  }
  if (r == 0) return false;  // still running
  roudi_status_ = r == *roudi_pid_ ? status : 0;
  roudi_pid_.reset();
  return true;
}

void SharedMemorySupervisor::stop_roudi(Duration grace) {
  if (!roudi_pid_ || reap_roudi(WNOHANG)) return;
  const pid_t pid = *roudi_pid_;
  kill(pid, SIGTERM);  // not yet reaped: the pid is still our child's
  const Time until = monotonic_now() + grace;
  while (monotonic_now() < until) {
    if (reap_roudi(WNOHANG)) return;
    sleep_for(kPollStep);
  }
  if (!usable_) {  // never ready, so nothing of ours is registered with it
    kill(pid, SIGKILL);
    reap_roudi(0);
    return;
  }
  // Still registered clients (this process among them) hold it: it exits after they do.
  logger("dds")->info("{} (pid {}) stops once the processes using its shared memory have exited", roudi_name_, pid);
}

bool SharedMemorySupervisor::poll() {
  if (roudi_lost_) return false;
  if (!usable_ || !roudi_pid_ || !reap_roudi(WNOHANG)) return true;
  roudi_lost_ = true;
  logger("dds")->error("{} {}: iceoryx shared memory is gone; same-host subscribers on shared memory receive "
                       "nothing until cairnd restarts",
                       roudi_name_, exit_text(roudi_status_));
  return false;
}

}  // namespace cairn::daemon
