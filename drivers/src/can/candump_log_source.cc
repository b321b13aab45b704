#include "cairn/drivers/can/candump_log_source.h"

#include <fstream>
#include <sstream>
#include <utility>

namespace cairn::drivers {

CandumpLogSource::CandumpLogSource(std::unique_ptr<std::istream> stream) : stream_(std::move(stream)) {}
CandumpLogSource::~CandumpLogSource() = default;

Result<std::unique_ptr<CandumpLogSource>> CandumpLogSource::open(const std::filesystem::path& path) {
  auto file = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!file->is_open()) return Error{"cannot open candump log '" + path.string() + "'"};
  return std::unique_ptr<CandumpLogSource>(new CandumpLogSource(std::move(file)));
}

std::unique_ptr<CandumpLogSource> CandumpLogSource::from_string(std::string text) {
  return std::unique_ptr<CandumpLogSource>(new CandumpLogSource(std::make_unique<std::istringstream>(std::move(text))));
}

Result<std::optional<CandumpLogFrame>> CandumpLogSource::next() {
  while (std::getline(*stream_, line_)) {
    ++stats_.lines;
    auto parsed = parse_candump_line(line_, stats_.lines);
    if (!parsed) {
      ++stats_.malformed_lines;
      return parsed.error();
    }
    if (parsed->kind == CandumpLineKind::kBlank) {
      ++stats_.blank_lines;
      continue;
    }
    if (parsed->kind == CandumpLineKind::kDropCount) {
      ++stats_.dropcount_lines;
      stats_.dropped_frames += parsed->dropped_frames;
      continue;
    }
    const CandumpRecord& record = parsed->record;
    auto size = encode_wire_frame(record.frame, wire_);
    if (!size) {
      ++stats_.malformed_lines;
      return Error{"line " + std::to_string(stats_.lines) + ": " + size.error().message};
    }
    ++stats_.frames;
    if (record.frame.extended) ++stats_.extended_frames;
    if (record.frame.rtr) ++stats_.rtr_frames;
    if (record.frame.fd) ++stats_.fd_frames;
    if (record.frame.error) ++stats_.error_frames;
    CandumpLogFrame frame;
    frame.log_time = record.timestamp;
    frame.interface = record.interface;
    frame.wire = std::span<const std::byte>(wire_.data(), *size);
    frame.frame = record.frame;
    frame.line_number = stats_.lines;
    frame.direction = record.direction;
    return std::optional<CandumpLogFrame>(frame);
  }
  if (stream_->bad()) return Error{"read error after line " + std::to_string(stats_.lines)};
  return std::optional<CandumpLogFrame>();
}

}  // namespace cairn::drivers
