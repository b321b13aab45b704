#include "numeric_text_lines.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

namespace cairn::mapping::detail {
namespace {
bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r'; }
}  // namespace

Result<void> for_each_numeric_line(
    std::string_view text, std::size_t field_count, std::string_view layout,
    const std::function<Result<void>(std::size_t line_number, std::span<const double> fields)>& on_line) {
  const std::string expected = "expected " + std::to_string(field_count) + " (" + std::string(layout) + ")";
  std::vector<double> fields(field_count);
  std::size_t line_number = 0;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    ++line_number;
    std::size_t count = 0;
    std::size_t i = 0;
    bool comment = false;
    while (i < line.size()) {
      while (i < line.size() && is_space(line[i])) ++i;
      if (i >= line.size()) break;
      if (count == 0 && line[i] == '#') {
        comment = true;
        break;
      }
      const std::size_t start = i;
      while (i < line.size() && !is_space(line[i])) ++i;
      const std::string_view token = line.substr(start, i - start);
      if (count == field_count) return Error{at_line(line_number, "more than " + std::to_string(field_count) +
                                                                      " fields; " + expected)};
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
      if (ec != std::errc() || ptr != token.data() + token.size() || !std::isfinite(value)) {
        return Error{at_line(line_number, "field " + std::to_string(count + 1) + " '" + std::string(token) +
                                              "' is not a finite number; " + expected)};
      }
      fields[count++] = value;
    }
    if (comment || count == 0) continue;
    if (count != field_count) return Error{at_line(line_number, std::to_string(count) + " fields; " + expected)};
    if (Result<void> r = on_line(line_number, fields); !r.ok()) return r;
  }
  return {};
}

Result<void> read_text_file(const std::string& path, std::string_view what, std::string& contents) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"cannot open " + std::string(what) + " '" + path + "'"};
  std::ostringstream buffer;
  buffer << in.rdbuf();
  contents = std::move(buffer).str();
  return {};
}

}  // namespace cairn::mapping::detail
