#pragma once
// A tcpdump capture of the UDP traffic on lo, for tests that check what DDS puts on the wire.
// tcpdump needs CAP_NET_RAW (the DDS tests run as root inside tests/netns-run); tcpdump_path() tells
// whether it is installed (Debian package tcpdump) so a test can skip without it. Test-only helper.

#include <chrono>
#include <filesystem>
#include <optional>
#include <string>

#include "process_runner.h"

namespace cairn::testing {

// tcpdump from PATH, if any.
std::optional<std::filesystem::path> tcpdump_path();

class LoopbackCapture {
 public:
  // Starts `tcpdump` capturing every UDP packet on lo, whole and unbuffered, into dir/capture.pcap, and
  // returns once it reports listening; throws std::runtime_error (with tcpdump's stderr) if it exits or
  // stays silent for `ready_timeout`.
  LoopbackCapture(const std::filesystem::path& tcpdump, const std::filesystem::path& dir,
                  std::chrono::milliseconds ready_timeout = std::chrono::seconds(10));

  // Stops tcpdump (SIGINT, so it flushes the file) and returns the raw pcap file, headers included.
  std::string stop();
  // tcpdump's stderr (after stop(): its packet counts).
  std::string log() const { return tcpdump_.stderr_text(); }

 private:
  std::filesystem::path file_;
  ChildProcess tcpdump_;
};

}  // namespace cairn::testing
