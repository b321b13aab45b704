#include "wire_capture.h"

#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace cairn::testing {

namespace fs = std::filesystem;

std::optional<fs::path> tcpdump_path() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path != nullptr ? path : "/usr/bin:/usr/sbin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / "tcpdump";
    if (access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return std::nullopt;
}

// --immediate-mode: without it the kernel hands packets over in blocks, and those still pending at
// SIGINT never reach the file.
LoopbackCapture::LoopbackCapture(const fs::path& tcpdump, const fs::path& dir, std::chrono::milliseconds ready_timeout)
    : file_(dir / "capture.pcap"),
      tcpdump_({tcpdump.string(), "-i", "lo", "--immediate-mode", "-U", "-s", "0", "-w", file_.string(), "udp"}, {},
               dir / "tcpdump") {
  const auto deadline = std::chrono::steady_clock::now() + ready_timeout;
  while (log().find("listening on lo") == std::string::npos) {
    if (!tcpdump_.running() || std::chrono::steady_clock::now() >= deadline) {
      throw std::runtime_error("tcpdump did not start capturing on lo: " + log());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string LoopbackCapture::stop() {
  tcpdump_.send_signal(SIGINT);
  if (!tcpdump_.wait_for(std::chrono::seconds(10))) throw std::runtime_error("tcpdump did not stop on SIGINT");
  return read_file(file_);
}

}  // namespace cairn::testing
