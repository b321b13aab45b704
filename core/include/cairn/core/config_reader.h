#pragma once
// Strict reading of YAML configuration (yaml-cpp underneath). Every problem throws cairn::ConfigError
// with file:line:column (1-based) and the expected form; nothing is silently defaulted or ignored:
//
//  * unknown keys: after reading a map, finish() throws on the first key nobody asked for, listing the
//    keys that are allowed there. A key that differs from a known key only by its unit suffix gets a
//    hint ("unknown key 'tilt_rad' in sources[0].actuated_mount: this key is in degrees, write
//    'tilt_deg'"), a near-typo gets "did you mean 'device'?";
//  * duplicate keys in a mapping (yaml-cpp keeps both silently) throw at the second occurrence;
//  * wrong types throw naming what was found and what was expected: a quoted string or "45deg" where
//    a number is expected, a map or list where a scalar is, a bool for a number, a fraction for an
//    integer (port: 2368.5), a negative value for an unsigned type, yes/no/on/off for a bool (only
//    true/false are booleans here);
//  * missing required keys throw at the position of the enclosing map;
//  * out-of-range values throw with the allowed range and the unit taken from the key's suffix
//    (_m, _s, _deg, _hz, _bytes, ...);
//  * enum-like values must be one of the listed names; the message lists them;
//  * YAML syntax errors are rethrown as ConfigError with yaml-cpp's position; an empty file (or one
//    holding only comments) and a top level that is not a map throw at the document's start.
//
// Usage: load a file, read keys with the typed getters (each getter also declares the key as known),
// descend with required_map()/optional_map()/required_map_list(), then call finish() on the top-level
// map once everything was read: finish() checks this map and, recursively, every sub-map obtained from
// it. Key paths in messages look like "sources[1].udp.streams[0]".
//
// A ConfigMap is a cheap handle (copies share the same state); not thread-safe; start-up code only.

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cairn/core/config_error.h"

namespace cairn {

// Allowed range of a numeric value: [min, max], or (min, max] with min_exclusive.
template <typename T>
struct Range {
  T min;
  T max;
  bool min_exclusive = false;
};

// One allowed name of an enum-valued key.
template <typename E>
struct EnumName {
  std::string_view name;
  E value;
};

// Numeric types the reader parses. Integers are decimal; floats accept decimal and exponent forms but
// not inf/nan.
template <typename T>
concept ConfigNumber = std::same_as<T, double> || std::same_as<T, float> || std::same_as<T, std::int32_t> ||
                       std::same_as<T, std::int64_t> || std::same_as<T, std::uint8_t> ||
                       std::same_as<T, std::uint16_t> || std::same_as<T, std::uint32_t> ||
                       std::same_as<T, std::uint64_t>;

template <typename T>
concept ConfigScalar = ConfigNumber<T> || std::same_as<T, bool> || std::same_as<T, std::string>;

class ConfigMap {
 public:
  // Parses a whole file; throws ConfigError (unreadable file, syntax error, empty, top level not a map,
  // more than one YAML document, duplicate keys at the top level). The file name in messages is
  // path as given.
  static ConfigMap load_file(const std::filesystem::path& path);
  // Same for text already in memory; file_name is only used in messages.
  static ConfigMap load_string(std::string_view yaml_text, const std::string& file_name);

  const std::string& file() const;
  const std::string& path() const;  // key path of this map: "" at top level, "sources[1].udp"
  ConfigMark mark() const;          // where the map starts
  // Where `key` is written; mark() when the key is absent.
  ConfigMark key_mark(std::string_view key) const;
  // Where the value of `key` starts; key_mark() when the key is absent or its value is empty.
  ConfigMark value_mark(std::string_view key) const;
  // "'port' in sources[0].udp.streams[1]" (or "'port'" at top level), as used in messages.
  std::string describe(std::string_view key) const;

  // True when the key is present. Declares the key as known (finish() will not reject it), but the
  // caller must still read it.
  bool has(std::string_view key);

  // Scalars. required() throws when absent; optional() returns default_value when absent (a key
  // written with an empty value is an error, not "absent"). Range checks are inclusive unless
  // Range::min_exclusive.
  template <ConfigScalar T>
  T required(std::string_view key);
  template <ConfigNumber T>
  T required(std::string_view key, const Range<T>& range);
  template <ConfigScalar T>
  T optional(std::string_view key, const T& default_value);
  template <ConfigNumber T>
  T optional(std::string_view key, const T& default_value, const Range<T>& range);

  // A string that must be one of `allowed`.
  std::string required_choice(std::string_view key, std::initializer_list<std::string_view> allowed);
  std::string optional_choice(std::string_view key, std::string_view default_value,
                              std::initializer_list<std::string_view> allowed);

  // An enum written as one of the names.
  template <typename E>
  E required_enum(std::string_view key, std::initializer_list<EnumName<E>> names) {
    std::vector<std::string_view> allowed;
    allowed.reserve(names.size());
    for (const EnumName<E>& entry : names) allowed.push_back(entry.name);
    return (names.begin() + choice_index(key, allowed))->value;
  }
  template <typename E>
  E optional_enum(std::string_view key, E default_value, std::initializer_list<EnumName<E>> names) {
    if (!has(key)) return default_value;
    return required_enum<E>(key, names);
  }

  // Lists of scalars. required_list() accepts any length (an empty list too); the fixed-size forms
  // ([x, y, z]) throw when the length differs, at the list's position.
  template <ConfigScalar T>
  std::vector<T> required_list(std::string_view key);
  template <ConfigNumber T, std::size_t N>
  std::array<T, N> required_array(std::string_view key) {
    return to_array<T, N>(list_impl<T>(key, N, nullptr));
  }
  template <ConfigNumber T, std::size_t N>
  std::array<T, N> required_array(std::string_view key, const Range<T>& range) {
    return to_array<T, N>(list_impl<T>(key, N, &range));
  }
  template <ConfigNumber T, std::size_t N>
  std::array<T, N> optional_array(std::string_view key, const std::array<T, N>& default_value) {
    if (!has(key)) return default_value;
    return required_array<T, N>(key);
  }
  template <ConfigNumber T, std::size_t N>
  std::array<T, N> optional_array(std::string_view key, const std::array<T, N>& default_value,
                                  const Range<T>& range) {
    if (!has(key)) return default_value;
    return required_array<T, N>(key, range);
  }

  // Sub-maps and lists of maps. The returned maps are finished by this map's finish().
  ConfigMap required_map(std::string_view key);
  std::optional<ConfigMap> optional_map(std::string_view key);
  std::vector<ConfigMap> required_map_list(std::string_view key);  // at least one element
  std::vector<ConfigMap> optional_map_list(std::string_view key);  // empty when absent

  // Cross-field validation errors, at this map's position or at the value of `key`.
  [[noreturn]] void fail(const std::string& message, const std::string& expected = {}) const;
  [[noreturn]] void fail_at(std::string_view key, const std::string& message,
                            const std::string& expected = {}) const;

  // Throws on the first key (in file order) of this map that no getter or has() asked about, then
  // checks every sub-map obtained from this one. Call once after reading everything.
  void finish();

 private:
  struct State;
  explicit ConfigMap(std::shared_ptr<State> state);

  [[noreturn]] void throw_missing(std::string_view key, const std::string& value_form) const;
  std::size_t choice_index(std::string_view key, const std::vector<std::string_view>& allowed);
  template <ConfigScalar T>
  std::vector<T> list_impl(std::string_view key, std::size_t exact_size, const Range<T>* range);
  template <ConfigNumber T, std::size_t N>
  static std::array<T, N> to_array(const std::vector<T>& values) {
    std::array<T, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = values[i];
    return out;
  }

  std::shared_ptr<State> state_;
};

// Implementation detail shared with tests: the hint appended to an unknown key's message, e.g.
// "this key is in degrees, write 'tilt_deg'" or "did you mean 'device'?"; empty when nothing is close.
std::string similar_key_hint(std::string_view unknown_key, const std::vector<std::string>& known_keys);

}  // namespace cairn
