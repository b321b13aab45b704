#include "cairn/drivers/can/candump_log.h"

#include <array>
#include <charconv>
#include <cstdint>

namespace cairn::drivers {
namespace {

constexpr std::string_view kDropCount = "DROPCOUNT:";
constexpr char kHexUpper[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool is_space(char c) { return c == ' ' || c == '\t'; }

class LineCursor {
 public:
  LineCursor(std::string_view line, std::size_t line_number) : line_(line), line_number_(line_number) {}

  bool done() const { return pos_ >= line_.size(); }
  char peek() const { return done() ? '\0' : line_[pos_]; }
  char take() { return done() ? '\0' : line_[pos_++]; }
  std::size_t pos() const { return pos_; }
  void skip_spaces() {
    while (!done() && is_space(line_[pos_])) ++pos_;
  }
  std::string_view take_token() {
    const std::size_t start = pos_;
    while (!done() && !is_space(line_[pos_])) ++pos_;
    return line_.substr(start, pos_ - start);
  }
  Error error(std::size_t at, const std::string& what, const std::string& expected) const {
    std::string message = "line " + std::to_string(line_number_) + ", column " + std::to_string(at + 1) + ": " + what;
    if (!expected.empty()) message += "; expected " + expected;
    return Error{std::move(message)};
  }

 private:
  std::string_view line_;
  std::size_t line_number_;
  std::size_t pos_ = 0;
};

// "(SSSSSSSSSS.uuuuuu)" → ns since the epoch.
Result<void> parse_timestamp(LineCursor& in, CandumpRecord& record) {
  const std::size_t start = in.pos();
  if (in.take() != '(') return in.error(start, "missing timestamp", "'(' SECONDS '.' FRACTION ')'");
  std::int64_t seconds = 0;
  int second_digits = 0;
  while (in.peek() >= '0' && in.peek() <= '9') {
    if (second_digits == 12) return in.error(in.pos(), "timestamp seconds too long", "at most 12 digits");
    seconds = seconds * 10 + (in.take() - '0');
    ++second_digits;
  }
  if (second_digits == 0) return in.error(in.pos(), "timestamp without seconds", "decimal digits after '('");
  if (in.peek() != '.') return in.error(in.pos(), "timestamp without fraction", "'.' and 6 or 9 digits");
  in.take();
  std::int64_t fraction = 0;
  int fraction_digits = 0;
  while (in.peek() >= '0' && in.peek() <= '9') {
    if (fraction_digits == 9) return in.error(in.pos(), "timestamp fraction too long", "6 or 9 digits");
    fraction = fraction * 10 + (in.take() - '0');
    ++fraction_digits;
  }
  if (fraction_digits != 6 && fraction_digits != 9) {
    return in.error(in.pos(), "timestamp fraction has " + std::to_string(fraction_digits) + " digits",
                    "6 (µs) or 9 (ns) digits");
  }
  if (in.peek() != ')') return in.error(in.pos(), "timestamp not closed", "')'");
  in.take();
  // Time is int64 ns: seconds up to 9 223 372 035 (year 2262).
  if (seconds > (INT64_MAX - 999'999'999) / 1'000'000'000) {
    return in.error(start + 1, "timestamp beyond the int64 nanosecond range", "seconds <= 9223372035");
  }
  if (fraction_digits == 6) fraction *= 1000;
  record.timestamp = Time::from_ns(seconds * 1'000'000'000 + fraction);
  record.fraction_digits = static_cast<std::uint8_t>(fraction_digits);
  return {};
}

// Hex bytes, optionally separated by '.', until '_', ' ' or the end; at most `max` bytes.
Result<void> parse_data(LineCursor& in, CanFrame& frame, std::size_t max) {
  std::size_t len = 0;
  while (!in.done() && !is_space(in.peek()) && in.peek() != '_') {
    if (in.peek() == '.') {
      in.take();
      continue;
    }
    const std::size_t at = in.pos();
    const int high = hex_value(in.take());
    const int low = hex_value(in.take());
    if (high < 0 || low < 0) return in.error(at, "bad data byte", "pairs of hex digits");
    if (len == max) {
      return in.error(at, "more than " + std::to_string(max) + " data bytes",
                      "at most " + std::to_string(max) + (frame.fd ? " bytes in a CAN FD frame" : " bytes in a classic frame"));
    }
    frame.data[len++] = static_cast<std::uint8_t>(high << 4 | low);
  }
  frame.len = static_cast<std::uint8_t>(len);
  return {};
}

Result<void> parse_frame(LineCursor& in, CanFrame& frame) {
  const std::size_t id_start = in.pos();
  std::uint32_t id = 0;
  int id_digits = 0;
  while (hex_value(in.peek()) >= 0) {
    if (id_digits == 8) return in.error(in.pos(), "CAN id longer than 8 hex digits", "3 or 8 hex digits and '#'");
    id = id << 4 | static_cast<std::uint32_t>(hex_value(in.take()));
    ++id_digits;
  }
  if (in.peek() != '#') return in.error(in.pos(), "CAN id not followed by '#'", "3 or 8 hex digits and '#'");
  if (id_digits == 3) {
    if (id > kCanSffMask) return in.error(id_start, "standard CAN id above 0x7FF", "3 hex digits 000..7FF");
    frame.id = id;
  } else if (id_digits == 8) {
    if ((id & kCanErrFlag) != 0) {
      frame.error = true;  // candump prints error frames as CAN_ERR_FLAG | class bits (§4.3)
    } else {
      frame.extended = true;
    }
    if ((id & (kCanEffFlag | kCanRtrFlag)) != 0) {
      return in.error(id_start, "CAN id above 29 bits", "8 hex digits 00000000..1FFFFFFF (or 2xxxxxxx for error frames)");
    }
    frame.id = id & kCanEffMask;
  } else {
    return in.error(id_start, "CAN id with " + std::to_string(id_digits) + " hex digits",
                    "3 digits (standard) or 8 digits (extended)");
  }
  in.take();  // '#'
  if (in.peek() == '#') {
    in.take();
    const std::size_t at = in.pos();
    const int flags = hex_value(in.take());
    if (flags < 0) return in.error(at, "CAN FD frame without flags nibble", "one hex digit after '##'");
    if ((flags & ~(kCanFdBrs | kCanFdEsi | kCanFdFdf)) != 0) {
      return in.error(at, "unknown CAN FD flag bits", "flags nibble with BRS=1, ESI=2 (FDF=4 ignored)");
    }
    if (frame.error) return in.error(id_start, "error frame written as CAN FD", "'#' for error frames");
    frame.fd = true;
    frame.fd_flags = static_cast<std::uint8_t>(flags & (kCanFdBrs | kCanFdEsi));
    if (auto data = parse_data(in, frame, kCanFdMaxData); !data) return data.error();
    if (!is_valid_canfd_length(frame.len)) {
      return in.error(at, "CAN FD frame with " + std::to_string(frame.len) + " data bytes",
                      "0..8, 12, 16, 20, 24, 32, 48 or 64 bytes");
    }
    return {};
  }
  if (in.peek() == 'R' || in.peek() == 'r') {
    in.take();
    frame.rtr = true;
    if (in.peek() >= '0' && in.peek() <= '8') frame.len = static_cast<std::uint8_t>(in.take() - '0');
  } else {
    if (auto data = parse_data(in, frame, kCanMaxData); !data) return data.error();
  }
  if (in.peek() == '_') {
    const std::size_t at = in.pos();
    in.take();
    const int dlc = hex_value(in.take());
    if (dlc < 9 || frame.len != 8) {
      return in.error(at, "bad raw DLC suffix", "'_' and 9..F after exactly 8 data bytes");
    }
    frame.raw_dlc = static_cast<std::uint8_t>(dlc);
  }
  return {};
}

void append_hex_byte(std::string& out, std::uint8_t byte) {
  out.push_back(kHexUpper[byte >> 4]);
  out.push_back(kHexUpper[byte & 0xF]);
}

void append_padded_decimal(std::string& out, std::int64_t value, int width) {
  std::array<char, 24> digits{};
  const auto result = std::to_chars(digits.data(), digits.data() + digits.size(), value);
  const auto count = static_cast<int>(result.ptr - digits.data());
  for (int i = count; i < width; ++i) out.push_back('0');
  out.append(digits.data(), result.ptr);
}

}  // namespace

Result<CandumpLine> parse_candump_line(std::string_view line, std::size_t line_number) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  CandumpLine result;
  LineCursor in(line, line_number);
  in.skip_spaces();
  if (in.done()) return result;  // kBlank
  if (line.substr(in.pos()).starts_with(kDropCount)) {
    result.kind = CandumpLineKind::kDropCount;
    const std::string_view rest = line.substr(in.pos() + kDropCount.size());
    const std::size_t dropped = rest.find("dropped ");
    if (dropped != std::string_view::npos) {
      const std::string_view number = rest.substr(dropped + 8);
      std::from_chars(number.data(), number.data() + number.size(), result.dropped_frames);
    }
    return result;
  }
  result.kind = CandumpLineKind::kFrame;
  CandumpRecord& record = result.record;
  if (auto stamp = parse_timestamp(in, record); !stamp) return stamp.error();
  if (!is_space(in.peek())) return in.error(in.pos(), "no space after the timestamp", "' ' INTERFACE");
  in.skip_spaces();
  const std::size_t interface_at = in.pos();
  record.interface = in.take_token();
  if (record.interface.empty()) return in.error(interface_at, "missing interface name", "e.g. can0");
  if (!is_space(in.peek())) return in.error(in.pos(), "missing frame after the interface", "' ' ID '#' DATA");
  in.skip_spaces();
  if (auto frame = parse_frame(in, record.frame); !frame) return frame.error();
  if (!in.done() && !is_space(in.peek())) {
    return in.error(in.pos(), "unexpected character '" + std::string(1, in.peek()) + "' in the frame",
                    "hex data bytes, then the end of the line or ' T' / ' R'");
  }
  in.skip_spaces();
  if (!in.done()) {
    const std::size_t at = in.pos();
    const char direction = in.take();
    in.skip_spaces();
    if ((direction != 'T' && direction != 'R') || !in.done()) {
      return in.error(at, "trailing text after the frame", "nothing, or ' T' / ' R' (candump -x)");
    }
    record.direction = direction;
  }
  return result;
}

Result<void> append_candump_line(const CandumpRecord& record, std::string& out, std::size_t interface_width) {
  if (record.timestamp.ns() < 0) return Error{"candump timestamp before the epoch"};
  if (record.fraction_digits != 6 && record.fraction_digits != 9) return Error{"fraction_digits must be 6 or 9"};
  if (record.interface.empty()) return Error{"empty interface name"};
  for (const char c : record.interface) {
    if (is_space(c) || c == '\n' || c == '\r') return Error{"interface name with whitespace"};
  }
  const CanFrame& frame = record.frame;
  std::array<std::byte, 72> scratch{};
  if (auto valid = encode_wire_frame(frame, scratch); !valid) return valid.error();
  if (frame.error && frame.fd) return Error{"an error frame cannot be CAN FD"};

  const std::int64_t seconds = record.timestamp.ns() / 1'000'000'000;
  std::int64_t fraction = record.timestamp.ns() % 1'000'000'000;
  if (record.fraction_digits == 6) fraction /= 1000;
  out.push_back('(');
  append_padded_decimal(out, seconds, 10);
  out.push_back('.');
  append_padded_decimal(out, fraction, record.fraction_digits);
  out.append(") ");
  for (std::size_t i = record.interface.size(); i < interface_width; ++i) out.push_back(' ');
  out.append(record.interface);
  out.push_back(' ');
  const bool eight_digits = frame.extended || frame.error;
  const std::uint32_t printed_id = frame.error ? (frame.id | kCanErrFlag) : frame.id;
  for (int shift = eight_digits ? 28 : 8; shift >= 0; shift -= 4) out.push_back(kHexUpper[(printed_id >> shift) & 0xF]);
  out.push_back('#');
  if (frame.fd) {
    out.push_back('#');
    out.push_back(kHexUpper[frame.fd_flags & 0xF]);
    for (std::size_t i = 0; i < frame.len; ++i) append_hex_byte(out, frame.data[i]);
  } else if (frame.rtr) {
    out.push_back('R');
    if (frame.len != 0) out.push_back(kHexUpper[frame.len]);
  } else {
    for (std::size_t i = 0; i < frame.len; ++i) append_hex_byte(out, frame.data[i]);
  }
  if (!frame.fd && frame.raw_dlc != 0) {
    out.push_back('_');
    out.push_back(kHexUpper[frame.raw_dlc]);
  }
  if (record.direction == 'T' || record.direction == 'R') {
    out.push_back(' ');
    out.push_back(record.direction);
  }
  out.push_back('\n');
  return {};
}

}  // namespace cairn::drivers
