#pragma once

// Shared reader for the whitespace-separated numeric text formats of evaluation (TUM trajectories, pose
// relations): one record per line, '#' lines and blank lines skipped, every field a finite number.

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "cairn/core/result.h"

namespace cairn::mapping::detail {

// Calls on_line(line_number, fields) for every data line of `text`, which must hold exactly `field_count`
// numbers; `layout` (e.g. "t x y z qx qy qz qw") names them in error messages, which start with "line N: ".
// Stops at the first malformed line or the first error on_line returns.
Result<void> for_each_numeric_line(
    std::string_view text, std::size_t field_count, std::string_view layout,
    const std::function<Result<void>(std::size_t line_number, std::span<const double> fields)>& on_line);

// Reads the whole file into `contents`; the error names the file and `what` ("trajectory file", …).
Result<void> read_text_file(const std::string& path, std::string_view what, std::string& contents);

inline std::string at_line(std::size_t line_number, const std::string& message) {
  return "line " + std::to_string(line_number) + ": " + message;
}

}  // namespace cairn::mapping::detail
