#pragma once
// Writes frames as a `candump -l` log (candump_log.h), e.g. to record live CAN traffic in the format
// canplayer and the reader here accept. Lines are buffered; flush() or destruction writes them out.
// Not thread-safe.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/can/candump_log.h"

namespace cairn::drivers {

struct CandumpLogWriterOptions {
  std::uint8_t fraction_digits = 6;  // 6 = µs like candump's default, 9 = ns
  std::size_t interface_width = 0;   // right-align interface names to this width (candump with several)
};

class CandumpLogWriter {
 public:
  // Creates (truncates) the file; Error when it cannot be created.
  static Result<std::unique_ptr<CandumpLogWriter>> create(const std::filesystem::path& path,
                                                          CandumpLogWriterOptions options = {});
  ~CandumpLogWriter();
  CandumpLogWriter(const CandumpLogWriter&) = delete;
  CandumpLogWriter& operator=(const CandumpLogWriter&) = delete;

  // One frame given as wire bytes (what CanSocket::receive delivers) stamped with `time` (ns since
  // the epoch: convert monotonic receive times to wall clock first if the log is for canplayer).
  Result<void> write(Time time, std::string_view interface, std::span<const std::byte> wire, char direction = 0);
  Result<void> write(Time time, std::string_view interface, const CanFrame& frame, char direction = 0);
  // Error when the OS refused the data (disk full, ...).
  Result<void> flush();

 private:
  CandumpLogWriter(std::FILE* file, CandumpLogWriterOptions options);
  std::FILE* file_;
  CandumpLogWriterOptions options_;
  std::string line_;
};

}  // namespace cairn::drivers
