#pragma once
// The one exception type of configuration loading. A configuration error names the place in the file
// (1-based line and column, as editors show them), what is wrong, and the form that was expected, so
// that start-up stops with a message the operator can act on without reading the source:
//
//   config/profiles/sim.yaml:12:7: unknown key 'rate' in sources[0]; expected one of: name, device, ...
//
// Thrown only at start-up (configuration, profile loading); hot paths return Result<> instead.

#include <stdexcept>
#include <string>

namespace cairn {

// A position in a configuration file. line/column are 1-based; 1:1 when the file has no content.
struct ConfigMark {
  std::string file;
  int line = 1;
  int column = 1;
};

class ConfigError : public std::runtime_error {
 public:
  // what() is "FILE:LINE:COL: message; expected <expected>", or "FILE:LINE:COL: message" when
  // expected is empty.
  ConfigError(const ConfigMark& mark, std::string message, std::string expected = {});

  const ConfigMark& mark() const noexcept { return mark_; }
  const std::string& file() const noexcept { return mark_.file; }
  int line() const noexcept { return mark_.line; }
  int column() const noexcept { return mark_.column; }
  const std::string& message() const noexcept { return message_; }    // without position
  const std::string& expected() const noexcept { return expected_; }  // the expected form, may be empty

 private:
  ConfigMark mark_;
  std::string message_;
  std::string expected_;
};

}  // namespace cairn
