// SharedMemorySupervisor without iceoryx: command-line handling, the RouDi lock seen in /proc/locks, and
// the start/fallback/stop paths with stand-in programs (sleep, false, a non-executable file) and
// stand-in probes. The lock file is a private one, so a RouDi running on the host changes nothing here.

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "cairn/core/time.h"
#include "cairn/daemon/shared_memory_supervisor.h"

namespace cairn::daemon {
namespace {

namespace fs = std::filesystem;

fs::path test_dir() {
  const fs::path dir = fs::path(testing::TempDir()) / "cairn_shared_memory_supervisor_test" /
                       testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::create_directories(dir);
  return dir;
}

SharedMemorySupervisorOptions options_with(const std::string& command, Duration timeout) {
  SharedMemorySupervisorOptions o;
  o.roudi_command = command;
  o.start_timeout = timeout;
  o.stop_grace = Duration::milliseconds(500);
  o.roudi_lock_file = test_dir() / "no-roudi.lock";  // absent: no RouDi runs
  return o;
}

// True when this process has no child left (running or unreaped).
bool no_child_left() {
  int status = 0;
  return waitpid(-1, &status, WNOHANG) < 0 && errno == ECHILD;
}

bool probe_never_returns() {
  while (true) pause();
}

TEST(SplitCommandLine, SplitsOnSpacesAndTabs) {
  EXPECT_EQ(split_command_line("iox-roudi"), (std::vector<std::string>{"iox-roudi"}));
  EXPECT_EQ(split_command_line("  iox-roudi \t-l  warning "),
            (std::vector<std::string>{"iox-roudi", "-l", "warning"}));
  EXPECT_TRUE(split_command_line(" \t ").empty());
  EXPECT_TRUE(split_command_line("").empty());
}

TEST(FindProgram, SearchesPathInOrderAndNeedsAnExecutableFile) {
  const fs::path dir = test_dir();
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  fs::create_directories(dir / "c" / "tool");  // a directory of that name is not a program
  std::ofstream(dir / "a" / "tool") << "not executable\n";
  std::ofstream(dir / "b" / "tool") << "#!/bin/sh\n";
  fs::permissions(dir / "b" / "tool", fs::perms::owner_all);
  const std::string path_env = (dir / "c").string() + ":" + (dir / "a").string() + ":" + (dir / "b").string();
  EXPECT_EQ(find_program("tool", path_env), dir / "b" / "tool");
  EXPECT_EQ(find_program("missing", path_env), std::nullopt);
  EXPECT_EQ(find_program((dir / "b" / "tool").string(), ""), dir / "b" / "tool");
  EXPECT_EQ(find_program((dir / "a" / "tool").string(), path_env), std::nullopt);
  EXPECT_EQ(find_program("", path_env), std::nullopt);
}

TEST(RunningRoudiPid, IsTheProcessHoldingTheLockFile) {
  const fs::path lock = test_dir() / "roudi.lock";
  EXPECT_EQ(running_roudi_pid(lock), std::nullopt) << "no file";
  const int fd = open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0600);
  ASSERT_GE(fd, 0);
  EXPECT_EQ(running_roudi_pid(lock), std::nullopt) << "file, no lock (a RouDi that died)";
  ASSERT_EQ(flock(fd, LOCK_EX | LOCK_NB), 0);
  EXPECT_EQ(running_roudi_pid(lock), getpid());
  flock(fd, LOCK_UN);
  EXPECT_EQ(running_roudi_pid(lock), std::nullopt);
  close(fd);
}

TEST(SharedMemorySupervisor, MissingProgramFallsBackAtOnceWithTheReason) {
  const Time t0 = monotonic_now();
  const SharedMemorySupervisor s(options_with("cairn-test-no-such-roudi -x", Duration::seconds(5.0)),
                                 [] { return true; });
  EXPECT_LT((monotonic_now() - t0).to_seconds(), 0.5);
  EXPECT_FALSE(s.usable());
  EXPECT_NE(s.description().find("cairn-test-no-such-roudi not found on PATH"), std::string::npos)
      << s.description();
  EXPECT_EQ(s.started_roudi_pid(), std::nullopt);
  EXPECT_TRUE(no_child_left());
}

TEST(SharedMemorySupervisor, ProgramThatCannotBeExecutedFallsBackWithTheReason) {
  const fs::path bogus = test_dir() / "bogus-roudi";
  std::ofstream(bogus) << "no interpreter line, not an ELF file\n";
  fs::permissions(bogus, fs::perms::owner_all);
  const Time t0 = monotonic_now();
  const SharedMemorySupervisor s(options_with(bogus.string(), Duration::seconds(5.0)), [] { return true; });
  EXPECT_LT((monotonic_now() - t0).to_seconds(), 0.5);
  EXPECT_FALSE(s.usable());
  EXPECT_NE(s.description().find("cannot run"), std::string::npos) << s.description();
  EXPECT_TRUE(no_child_left());
}

TEST(SharedMemorySupervisor, ProgramThatExitsBeforeReadyIsReportedBeforeTheTimeout) {
  const Time t0 = monotonic_now();
  const SharedMemorySupervisor s(options_with("false", Duration::seconds(5.0)), probe_never_returns);
  EXPECT_LT((monotonic_now() - t0).to_seconds(), 2.0);
  EXPECT_FALSE(s.usable());
  EXPECT_NE(s.description().find("false exited with status 1 before it was ready"), std::string::npos)
      << s.description();
  EXPECT_TRUE(no_child_left());
}

TEST(SharedMemorySupervisor, NeverReadyRoudiIsStoppedAtTheTimeout) {
  const Time t0 = monotonic_now();
  const SharedMemorySupervisor s(options_with("sleep 100", Duration::milliseconds(600)), probe_never_returns);
  const double took_s = (monotonic_now() - t0).to_seconds();
  EXPECT_GE(took_s, 0.55);
  EXPECT_LT(took_s, 0.6 + 0.5 + 0.3);  // timeout + stop_grace + margin
  EXPECT_FALSE(s.usable());
  EXPECT_NE(s.description().find("not ready within 0.6 s"), std::string::npos) << s.description();
  EXPECT_EQ(s.started_roudi_pid(), std::nullopt);
  EXPECT_TRUE(no_child_left()) << "RouDi stand-in or probe left behind";
}

TEST(SharedMemorySupervisor, FailingProbeIsRetriedUntilTheTimeout) {
  const Time t0 = monotonic_now();
  const SharedMemorySupervisor s(options_with("sleep 100", Duration::milliseconds(500)), [] { return false; });
  EXPECT_GE((monotonic_now() - t0).to_seconds(), 0.35);
  EXPECT_FALSE(s.usable());
  EXPECT_NE(s.description().find("probe exited with status 1"), std::string::npos) << s.description();
  EXPECT_TRUE(no_child_left());
}

TEST(SharedMemorySupervisor, ReadyRoudiIsSupervisedAndStoppedOnDestruction) {
  pid_t pid = 0;
  {
    SharedMemorySupervisor s(options_with("sleep 100", Duration::seconds(5.0)), [] { return true; });
    ASSERT_TRUE(s.usable()) << s.description();
    EXPECT_NE(s.description().find("sleep started by cairnd (pid"), std::string::npos) << s.description();
    ASSERT_TRUE(s.started_roudi_pid().has_value());
    pid = *s.started_roudi_pid();
    EXPECT_EQ(kill(pid, 0), 0);
    EXPECT_EQ(getpgid(pid), pid) << "own process group";
    EXPECT_TRUE(s.poll());
  }
  EXPECT_TRUE(no_child_left()) << "pid " << pid << " not reaped";
}

TEST(SharedMemorySupervisor, PollReportsARoudiThatDied) {
  SharedMemorySupervisor s(options_with("sleep 100", Duration::seconds(5.0)), [] { return true; });
  ASSERT_TRUE(s.usable()) << s.description();
  ASSERT_TRUE(s.started_roudi_pid().has_value());
  EXPECT_TRUE(s.poll());
  kill(*s.started_roudi_pid(), SIGKILL);
  bool alive = true;
  for (int i = 0; i < 200 && alive; ++i) {
    alive = s.poll();
    if (alive) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(alive);
  EXPECT_FALSE(s.poll()) << "stays lost";
  EXPECT_EQ(s.started_roudi_pid(), std::nullopt);
  EXPECT_TRUE(no_child_left());
}

}  // namespace
}  // namespace cairn::daemon
