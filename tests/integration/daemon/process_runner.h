#pragma once
// Starts a child process (cairnd, cairn) for integration tests, with its output in files, and waits
// for it with a deadline. Test-only helper.

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace cairn::testing {

class ChildProcess {
 public:
  // Starts `argv[0]` with `argv`, extra environment `env`, stdout/stderr into `log_prefix`.out/.err.
  ChildProcess(const std::vector<std::string>& argv, const std::map<std::string, std::string>& env,
               const std::filesystem::path& log_prefix);
  ~ChildProcess();

  void send_signal(int signal) const;
  // Exit status (WEXITSTATUS, or 128 + signal) once it exits within `timeout`; nullopt otherwise.
  std::optional<int> wait_for(std::chrono::milliseconds timeout);
  bool running();
  pid_t pid() const { return pid_; }
  std::string stdout_text() const;
  std::string stderr_text() const;

 private:
  pid_t pid_ = -1;
  std::optional<int> status_;
  std::filesystem::path log_prefix_;
};

// Runs to completion (at most `timeout`) and returns the exit status; output in the log files.
int run_to_completion(const std::vector<std::string>& argv, const std::filesystem::path& log_prefix,
                      std::chrono::milliseconds timeout = std::chrono::seconds(120));

std::string read_file(const std::filesystem::path& path);
std::filesystem::path fresh_temp_dir(const std::string& name);

}  // namespace cairn::testing
