#include "cairn/drivers/can/candump_log_writer.h"

#include <cerrno>
#include <cstring>

namespace cairn::drivers {

CandumpLogWriter::CandumpLogWriter(std::FILE* file, CandumpLogWriterOptions options) : file_(file), options_(options) {}

CandumpLogWriter::~CandumpLogWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

Result<std::unique_ptr<CandumpLogWriter>> CandumpLogWriter::create(const std::filesystem::path& path,
                                                                   CandumpLogWriterOptions options) {
  if (options.fraction_digits != 6 && options.fraction_digits != 9) return Error{"fraction_digits must be 6 or 9"};
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    return Error{"cannot create candump log '" + path.string() + "': " + std::strerror(errno)};
  }
  return std::unique_ptr<CandumpLogWriter>(new CandumpLogWriter(file, options));
}

Result<void> CandumpLogWriter::write(Time time, std::string_view interface, std::span<const std::byte> wire,
                                     char direction) {
  auto frame = decode_wire_frame(wire);
  if (!frame) return frame.error();
  return write(time, interface, *frame, direction);
}

Result<void> CandumpLogWriter::write(Time time, std::string_view interface, const CanFrame& frame, char direction) {
  CandumpRecord record;
  record.timestamp = time;
  record.interface = interface;
  record.frame = frame;
  record.direction = direction;
  record.fraction_digits = options_.fraction_digits;
  line_.clear();
  if (auto ok = append_candump_line(record, line_, options_.interface_width); !ok) return ok;
  if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size()) {
    return Error{std::string("candump log write failed: ") + std::strerror(errno)};
  }
  return {};
}

Result<void> CandumpLogWriter::flush() {
  if (std::fflush(file_) != 0) return Error{std::string("candump log flush failed: ") + std::strerror(errno)};
  return {};
}

}  // namespace cairn::drivers
