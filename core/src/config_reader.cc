#include "cairn/core/config_reader.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>
#include <type_traits>
#include <utility>

namespace cairn {

ConfigError::ConfigError(const ConfigMark& mark, std::string message, std::string expected)
    : std::runtime_error(mark.file + ":" + std::to_string(mark.line) + ":" + std::to_string(mark.column) +
                         ": " + message + (expected.empty() ? std::string() : "; expected " + expected)),
      mark_(mark),
      message_(std::move(message)),
      expected_(std::move(expected)) {}

namespace {

constexpr std::size_t kAnySize = std::numeric_limits<std::size_t>::max();

// Unit suffixes of key names: suffix, name used in hints, symbol used after ranges.
struct UnitSuffix {
  std::string_view suffix;
  std::string_view long_name;
  std::string_view symbol;
};
constexpr UnitSuffix kUnitSuffixes[] = {
    {"_m", "metres", "m"},           {"_mm", "millimetres", "mm"},   {"_cm", "centimetres", "cm"},
    {"_km", "kilometres", "km"},     {"_s", "seconds", "s"},         {"_ms", "milliseconds", "ms"},
    {"_us", "microseconds", "us"},   {"_ns", "nanoseconds", "ns"},   {"_min", "minutes", "min"},
    {"_deg", "degrees", "degrees"},  {"_rad", "radians", "rad"},     {"_hz", "hertz", "Hz"},
    {"_khz", "kilohertz", "kHz"},    {"_rpm", "revolutions per minute", "rpm"},
    {"_bytes", "bytes", "bytes"},    {"_kb", "kilobytes", "kB"},     {"_mb", "megabytes", "MB"},
    {"_kib", "kibibytes", "KiB"},    {"_mib", "mebibytes", "MiB"},   {"_bits", "bits", "bits"},
    {"_mps", "metres per second", "m/s"}, {"_dps", "degrees per second", "deg/s"},
    {"_g", "standard gravity", "g"},
};

const UnitSuffix* unit_of(std::string_view key) {
  const UnitSuffix* best = nullptr;
  for (const UnitSuffix& unit : kUnitSuffixes) {
    if (key.size() > unit.suffix.size() && key.ends_with(unit.suffix) &&
        (best == nullptr || unit.suffix.size() > best->suffix.size())) {
      best = &unit;
    }
  }
  return best;
}

std::string_view stem_of(std::string_view key) {
  const UnitSuffix* unit = unit_of(key);
  return unit == nullptr ? key : key.substr(0, key.size() - unit->suffix.size());
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0U : 1U)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

ConfigMark to_mark(const std::string& file, const YAML::Mark& mark) {
  if (mark.line < 0 || mark.column < 0) return ConfigMark{file, 1, 1};
  return ConfigMark{file, mark.line + 1, mark.column + 1};
}

std::string quote(std::string_view text) { return "'" + std::string(text) + "'"; }

template <typename T>
std::string format_number(T value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

std::string join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& item : items) {
    if (!out.empty()) out += ", ";
    out += item;
  }
  return out;
}

std::string join(const std::vector<std::string_view>& items) {
  std::vector<std::string> strings(items.begin(), items.end());
  return join(strings);
}

std::string unit_phrase(std::string_view key) {
  const UnitSuffix* unit = unit_of(key);
  return unit == nullptr ? std::string() : " " + std::string(unit->symbol);
}

template <typename T>
std::string range_text(const Range<T>& range) {
  return std::string(range.min_exclusive ? "(" : "[") + format_number(range.min) + ", " +
         format_number(range.max) + "]";
}

// The expected form of a scalar value, e.g. "an integer in [1, 65535]" or "a number in [0, 90] degrees".
template <typename T>
std::string expected_form(std::string_view key, const Range<T>* range) {
  if constexpr (std::is_same_v<T, bool>) {
    return "true or false";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return "a string";
  } else if constexpr (std::is_integral_v<T>) {
    const Range<T> natural{std::numeric_limits<T>::min(), std::numeric_limits<T>::max()};
    return "an integer in " + range_text(range != nullptr ? *range : natural) + unit_phrase(key);
  } else {
    if (range != nullptr) return "a number in " + range_text(*range) + unit_phrase(key);
    const UnitSuffix* unit = unit_of(key);
    return unit == nullptr ? std::string("a number") : "a number in " + std::string(unit->long_name);
  }
}

// What a node holds, for "got ..." in messages.
std::string describe_node(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined: return "nothing";
    case YAML::NodeType::Scalar: break;
  }
  if (node.Tag() == "!") return "the quoted string \"" + node.Scalar() + "\"";
  return quote(node.Scalar());
}

bool is_plain(const YAML::Node& node) { return node.Tag() == "?"; }

bool looks_boolean(std::string_view text) {
  static constexpr std::string_view kWords[] = {"true", "false", "True", "False", "TRUE", "FALSE", "yes", "no",
                                                "Yes", "No", "YES", "NO", "on", "off", "On", "Off", "ON",
                                                "OFF", "y", "n"};
  return std::find(std::begin(kWords), std::end(kWords), text) != std::end(kWords);
}

// Parses the whole text as a finite double.
std::optional<double> parse_double(std::string_view text) {
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  if (text.empty()) return std::nullopt;
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(value)) return std::nullopt;
  return value;
}

// "45deg", "2.5 m": a number followed by letters.
bool number_with_unit(std::string_view text) {
  std::size_t i = 0;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) ++i;
  const std::size_t digits_start = i;
  while (i < text.size() && ((text[i] >= '0' && text[i] <= '9') || text[i] == '.')) ++i;
  if (i == digits_start) return false;
  while (i < text.size() && text[i] == ' ') ++i;
  return i < text.size() && ((text[i] >= 'a' && text[i] <= 'z') || (text[i] >= 'A' && text[i] <= 'Z') ||
                             text[i] == '%' || static_cast<unsigned char>(text[i]) >= 0x80);
}

struct ValueContext {
  std::string file;
  std::string description;  // "'port' in sources[0].udp"
  std::string_view unit_key;  // the key whose suffix gives the unit
  const YAML::Node* key_node;  // for positions of empty values; null for list elements
};

[[noreturn]] void throw_at(const ValueContext& context, const YAML::Node& value, const std::string& message,
                           const std::string& expected) {
  const bool empty = value.IsNull() || !value.IsDefined();
  const YAML::Node& where = empty && context.key_node != nullptr ? *context.key_node : value;
  throw ConfigError(to_mark(context.file, where.Mark()), message, expected);
}

template <typename T>
T parse_scalar(const ValueContext& context, const YAML::Node& value, const Range<T>* range) {
  const std::string expected = expected_form<T>(context.unit_key, range);
  if (value.IsNull() || !value.IsDefined()) {
    throw_at(context, value, "missing value for " + context.description, expected);
  }
  if (!value.IsScalar()) {
    throw_at(context, value, "wrong type for " + context.description + ": got " + describe_node(value), expected);
  }
  const std::string& text = value.Scalar();
  if constexpr (std::is_same_v<T, std::string>) {
    if (!is_plain(value) && value.Tag() != "!" && value.Tag() != "tag:yaml.org,2002:str") {
      throw_at(context, value, "unsupported tag '" + value.Tag() + "' on " + context.description, expected);
    }
    return text;
  } else {
    if (!is_plain(value)) {
      bool unquoted_fits = false;
      if constexpr (std::is_same_v<T, bool>) {
        unquoted_fits = text == "true" || text == "false";
      } else {
        unquoted_fits = parse_double(text).has_value();
      }
      const std::string what = value.Tag() == "!" ? "wrong type for " + context.description + ": got " +
                                                        describe_node(value) +
                                                        (unquoted_fits ? " (remove the quotes)" : "")
                                                  : "unsupported tag '" + value.Tag() + "' on " + context.description;
      throw_at(context, value, what, expected);
    }
    if constexpr (std::is_same_v<T, bool>) {
      if (text == "true") return true;
      if (text == "false") return false;
      throw_at(context, value,
               "wrong type for " + context.description + ": got " + quote(text) +
                   (looks_boolean(text) ? " (only true and false are booleans here)" : ""),
               expected);
    } else {
      const std::string got = "wrong type for " + context.description + ": got ";
      const auto not_a_number = [&]() {
        if (number_with_unit(text)) {
          throw_at(context, value,
                   got + quote(text) + " (write the bare number: the unit is part of the key name)", expected);
        }
        throw_at(context, value, got + quote(text), expected);
      };
      if (looks_boolean(text)) {
        throw_at(context, value, got + "the boolean " + text, expected);
      }
      T parsed{};
      if constexpr (std::is_integral_v<T>) {
        std::string_view digits(text);
        if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
        const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), parsed);
        const bool whole = !digits.empty() && end == digits.data() + digits.size();
        if (!whole || error == std::errc::invalid_argument) {
          const std::optional<double> as_double = parse_double(text);
          if (as_double && std::is_unsigned_v<T> && *as_double < 0.0 && std::trunc(*as_double) == *as_double) {
            throw_at(context, value, "negative value " + text + " for " + context.description, expected);
          }
          if (as_double) {
            throw_at(context, value,
                     context.description + " must be an integer, got the fractional number " + text, expected);
          }
          not_a_number();
        }
        if (error == std::errc::result_out_of_range) {
          throw_at(context, value, "value " + text + " for " + context.description + " is out of range",
                   expected);
        }
      } else {
        const std::optional<double> as_double = parse_double(text);
        if (!as_double) not_a_number();
        if (std::is_same_v<T, float> && std::abs(*as_double) > std::numeric_limits<float>::max()) {
          throw_at(context, value, "value " + text + " for " + context.description + " is out of range",
                   expected);
        }
        parsed = static_cast<T>(*as_double);
      }
      if (range != nullptr) {
        const bool below = range->min_exclusive ? !(parsed > range->min) : parsed < range->min;
        if (below || parsed > range->max) {
          throw_at(context, value, "value " + text + " for " + context.description + " is out of range",
                   expected);
        }
      }
      return parsed;
    }
  }
}

}  // namespace

std::string similar_key_hint(std::string_view unknown_key, const std::vector<std::string>& known_keys) {
  const std::string_view unknown_stem = stem_of(unknown_key);
  const UnitSuffix* unknown_unit = unit_of(unknown_key);
  for (const std::string& known : known_keys) {
    const UnitSuffix* known_unit = unit_of(known);
    if (stem_of(known) == unknown_stem && known_unit != unknown_unit) {
      if (known_unit == nullptr) return "this key takes no unit suffix, write " + quote(known);
      return "this key is in " + std::string(known_unit->long_name) + ", write " + quote(known);
    }
  }
  const std::size_t allowed = unknown_key.size() >= 6 ? 2 : 1;
  const std::string* best = nullptr;
  std::size_t best_distance = allowed + 1;
  for (const std::string& known : known_keys) {
    const std::size_t distance = edit_distance(unknown_key, known);
    if (distance < best_distance) {
      best_distance = distance;
      best = &known;
    }
  }
  if (best != nullptr) return "did you mean " + quote(*best) + "?";
  return {};
}

struct ConfigMap::State {
  YAML::Node node;
  std::shared_ptr<const std::string> file;
  std::string path;
  std::vector<std::string> known;  // in the order asked, for "expected one of"
  std::vector<std::shared_ptr<State>> children;

  struct Entry {
    YAML::Node key;
    YAML::Node value;
  };

  std::optional<Entry> find(std::string_view name) const {
    for (const auto& item : node) {
      if (item.first.Scalar() == name) return Entry{item.first, item.second};
    }
    return std::nullopt;
  }

  void note_known(std::string_view name) {
    if (std::find(known.begin(), known.end(), name) == known.end()) known.emplace_back(name);
  }

  std::string child_path(std::string_view name) const {
    return path.empty() ? std::string(name) : path + "." + std::string(name);
  }

  std::string describe(std::string_view name) const {
    return path.empty() ? quote(name) : quote(name) + " in " + path;
  }

  ConfigMark mark_of(const YAML::Node& n) const { return to_mark(*file, n.Mark()); }

  // Keys must be plain scalars and appear once.
  void check_keys() const {
    std::vector<std::pair<std::string, YAML::Mark>> seen;
    for (const auto& item : node) {
      const YAML::Node key = item.first;
      if (!key.IsScalar()) {
        throw ConfigError(mark_of(key), "a key in " + (path.empty() ? std::string("the top level") : path) +
                                            " is " + describe_node(key),
                          "a plain name");
      }
      for (const auto& [name, first] : seen) {
        if (name == key.Scalar()) {
          throw ConfigError(mark_of(key),
                            "duplicate key " + describe(name) + " (first written at line " +
                                std::to_string(first.line + 1) + ")",
                            "each key at most once per map");
        }
      }
      seen.emplace_back(key.Scalar(), key.Mark());
    }
  }
};

ConfigMap::ConfigMap(std::shared_ptr<State> state) : state_(std::move(state)) { state_->check_keys(); }

ConfigMap ConfigMap::load_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(ConfigMark{path.string(), 1, 1}, "cannot open the configuration file", "a readable YAML file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return load_string(text.str(), path.string());
}

ConfigMap ConfigMap::load_string(std::string_view yaml_text, const std::string& file_name) {
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(std::string(yaml_text));
  } catch (const YAML::ParserException& error) {
    throw ConfigError(to_mark(file_name, error.mark), "YAML syntax error: " + error.msg, "valid YAML");
  } catch (const YAML::Exception& error) {
    throw ConfigError(to_mark(file_name, error.mark), "cannot parse YAML: " + error.msg, "valid YAML");
  }
  const std::string top_level_form = "a map of keys at the top level";
  if (documents.empty() || documents.front().IsNull() || !documents.front().IsDefined()) {
    throw ConfigError(ConfigMark{file_name, 1, 1}, "the file is empty", top_level_form);
  }
  const YAML::Node& root = documents.front();
  if (!root.IsMap()) {
    throw ConfigError(to_mark(file_name, root.Mark()), "the top level is " + describe_node(root), top_level_form);
  }
  if (documents.size() > 1) {
    throw ConfigError(to_mark(file_name, documents[1].Mark()), "more than one YAML document in the file",
                      "a single document");
  }
  auto state = std::make_shared<State>();
  state->node = root;
  state->file = std::make_shared<const std::string>(file_name);
  return ConfigMap(std::move(state));
}

const std::string& ConfigMap::file() const { return *state_->file; }
const std::string& ConfigMap::path() const { return state_->path; }
ConfigMark ConfigMap::mark() const { return state_->mark_of(state_->node); }

ConfigMark ConfigMap::key_mark(std::string_view key) const {
  const auto entry = state_->find(key);
  return entry ? state_->mark_of(entry->key) : mark();
}

ConfigMark ConfigMap::value_mark(std::string_view key) const {
  const auto entry = state_->find(key);
  if (!entry) return mark();
  if (entry->value.IsNull() || !entry->value.IsDefined()) return state_->mark_of(entry->key);
  return state_->mark_of(entry->value);
}

std::string ConfigMap::describe(std::string_view key) const { return state_->describe(key); }

bool ConfigMap::has(std::string_view key) {
  state_->note_known(key);
  return state_->find(key).has_value();
}

void ConfigMap::throw_missing(std::string_view key, const std::string& value_form) const {
  std::string message = "missing required key " + describe(key);
  for (const auto& item : state_->node) {
    const std::string candidate = item.first.Scalar();
    if (std::find(state_->known.begin(), state_->known.end(), candidate) != state_->known.end()) continue;
    const std::string hint = similar_key_hint(candidate, {std::string(key)});
    if (!hint.empty()) {
      message += " (found " + quote(candidate) + ": " + hint + ")";
      break;
    }
  }
  throw ConfigError(mark(), message, "a key " + quote(key) + " with " + value_form);
}

template <ConfigScalar T>
T ConfigMap::required(std::string_view key) {
  state_->note_known(key);
  const auto entry = state_->find(key);
  if (!entry) throw_missing(key, expected_form<T>(key, nullptr));
  return parse_scalar<T>(ValueContext{file(), describe(key), key, &entry->key}, entry->value, nullptr);
}

template <ConfigNumber T>
T ConfigMap::required(std::string_view key, const Range<T>& range) {
  state_->note_known(key);
  const auto entry = state_->find(key);
  if (!entry) throw_missing(key, expected_form<T>(key, &range));
  return parse_scalar<T>(ValueContext{file(), describe(key), key, &entry->key}, entry->value, &range);
}

template <ConfigScalar T>
T ConfigMap::optional(std::string_view key, const T& default_value) {
  if (!has(key)) return default_value;
  return required<T>(key);
}

template <ConfigNumber T>
T ConfigMap::optional(std::string_view key, const T& default_value, const Range<T>& range) {
  if (!has(key)) return default_value;
  return required<T>(key, range);
}

std::size_t ConfigMap::choice_index(std::string_view key, const std::vector<std::string_view>& allowed) {
  state_->note_known(key);
  const std::string form = "one of: " + join(allowed);
  const auto entry = state_->find(key);
  if (!entry) throw_missing(key, form);
  const ValueContext context{file(), describe(key), key, &entry->key};
  if (entry->value.IsNull() || !entry->value.IsScalar()) {
    throw_at(context, entry->value,
             (entry->value.IsNull() ? "missing value for " : "wrong type for ") + describe(key) +
                 (entry->value.IsNull() ? std::string() : ": got " + describe_node(entry->value)),
             form);
  }
  const std::string& text = entry->value.Scalar();
  const auto found = std::find(allowed.begin(), allowed.end(), text);
  if (found == allowed.end()) {
    throw_at(context, entry->value, "bad value " + quote(text) + " for " + describe(key), form);
  }
  return static_cast<std::size_t>(found - allowed.begin());
}

std::string ConfigMap::required_choice(std::string_view key, std::initializer_list<std::string_view> allowed) {
  const std::vector<std::string_view> names(allowed);
  return std::string(names[choice_index(key, names)]);
}

std::string ConfigMap::optional_choice(std::string_view key, std::string_view default_value,
                                       std::initializer_list<std::string_view> allowed) {
  if (!has(key)) return std::string(default_value);
  return required_choice(key, allowed);
}

template <ConfigScalar T>
std::vector<T> ConfigMap::required_list(std::string_view key) {
  return list_impl<T>(key, kAnySize, nullptr);
}

template <ConfigScalar T>
std::vector<T> ConfigMap::list_impl(std::string_view key, std::size_t exact_size, const Range<T>* range) {
  state_->note_known(key);
  const std::string element_form = expected_form<T>(key, range);
  const std::string form = exact_size == kAnySize
                               ? "a list of " + element_form + " values"
                               : "a list of " + std::to_string(exact_size) + " values, each " + element_form;
  const auto entry = state_->find(key);
  if (!entry) throw_missing(key, form);
  const ValueContext context{file(), describe(key), key, &entry->key};
  if (!entry->value.IsSequence()) {
    throw_at(context, entry->value,
             (entry->value.IsNull() ? "missing value for " + describe(key)
                                    : "wrong type for " + describe(key) + ": got " + describe_node(entry->value)),
             form);
  }
  if (exact_size != kAnySize && entry->value.size() != exact_size) {
    throw_at(context, entry->value,
             "wrong length for " + describe(key) + ": got " + std::to_string(entry->value.size()) + " values", form);
  }
  std::vector<T> out;
  out.reserve(entry->value.size());
  std::size_t index = 0;
  for (auto it = entry->value.begin(); it != entry->value.end(); ++it, ++index) {
    const ValueContext element{file(),
                               "element " + std::to_string(index) + " of " + describe(key),
                               key,
                               nullptr};
    out.push_back(parse_scalar<T>(element, *it, range));
  }
  return out;
}

ConfigMap ConfigMap::required_map(std::string_view key) {
  state_->note_known(key);
  const auto entry = state_->find(key);
  if (!entry) throw_missing(key, "a map");
  if (!entry->value.IsMap()) {
    const ValueContext context{file(), describe(key), key, &entry->key};
    throw_at(context, entry->value,
             (entry->value.IsNull() ? "missing value for " + describe(key)
                                    : "wrong type for " + describe(key) + ": got " + describe_node(entry->value)),
             "a map (write {} for all defaults)");
  }
  auto child = std::make_shared<State>();
  child->node = entry->value;
  child->file = state_->file;
  child->path = state_->child_path(key);
  ConfigMap map(child);
  state_->children.push_back(std::move(child));
  return map;
}

std::optional<ConfigMap> ConfigMap::optional_map(std::string_view key) {
  if (!has(key)) return std::nullopt;
  return required_map(key);
}

std::vector<ConfigMap> ConfigMap::required_map_list(std::string_view key) {
  state_->note_known(key);
  const std::string form = "a list of maps";
  const auto entry = state_->find(key);
  if (!entry) throw_missing(key, form);
  const ValueContext context{file(), describe(key), key, &entry->key};
  if (!entry->value.IsSequence()) {
    throw_at(context, entry->value,
             (entry->value.IsNull() ? "missing value for " + describe(key)
                                    : "wrong type for " + describe(key) + ": got " + describe_node(entry->value)),
             form);
  }
  if (entry->value.size() == 0) {
    throw_at(context, entry->value, "empty list for " + describe(key), "at least one map");
  }
  std::vector<ConfigMap> out;
  std::size_t index = 0;
  for (auto it = entry->value.begin(); it != entry->value.end(); ++it, ++index) {
    const std::string element_path = state_->child_path(key) + "[" + std::to_string(index) + "]";
    if (!it->IsMap()) {
      const ValueContext element{file(), element_path, key, nullptr};
      throw_at(element, *it, "wrong type for " + element_path + ": got " + describe_node(*it), "a map");
    }
    auto child = std::make_shared<State>();
    child->node = static_cast<const YAML::Node&>(*it);
    child->file = state_->file;
    child->path = element_path;
    out.push_back(ConfigMap(child));
    state_->children.push_back(std::move(child));
  }
  return out;
}

std::vector<ConfigMap> ConfigMap::optional_map_list(std::string_view key) {
  if (!has(key)) return {};
  return required_map_list(key);
}

void ConfigMap::fail(const std::string& message, const std::string& expected) const {
  throw ConfigError(mark(), message, expected);
}

void ConfigMap::fail_at(std::string_view key, const std::string& message, const std::string& expected) const {
  throw ConfigError(value_mark(key), message, expected);
}

void ConfigMap::finish() {
  for (const auto& item : state_->node) {
    const std::string name = item.first.Scalar();
    if (std::find(state_->known.begin(), state_->known.end(), name) != state_->known.end()) continue;
    std::string message = "unknown key " + quote(name) + " " +
                          (state_->path.empty() ? std::string("at the top level") : "in " + state_->path);
    const std::string hint = similar_key_hint(name, state_->known);
    if (!hint.empty()) message += ": " + hint;
    throw ConfigError(state_->mark_of(item.first), message,
                      state_->known.empty() ? std::string("no keys here") : "one of: " + join(state_->known));
  }
  for (const std::shared_ptr<State>& child : state_->children) ConfigMap(child).finish();
}

#define CAIRN_CONFIG_INSTANTIATE_SCALAR(T)                                       \
  template T ConfigMap::required<T>(std::string_view);                           \
  template T ConfigMap::optional<T>(std::string_view, const T&);                 \
  template std::vector<T> ConfigMap::required_list<T>(std::string_view);         \
  template std::vector<T> ConfigMap::list_impl<T>(std::string_view, std::size_t, const Range<T>*);

#define CAIRN_CONFIG_INSTANTIATE_NUMBER(T)                                       \
  CAIRN_CONFIG_INSTANTIATE_SCALAR(T)                                             \
  template T ConfigMap::required<T>(std::string_view, const Range<T>&);          \
  template T ConfigMap::optional<T>(std::string_view, const T&, const Range<T>&);

CAIRN_CONFIG_INSTANTIATE_SCALAR(bool)
CAIRN_CONFIG_INSTANTIATE_SCALAR(std::string)
CAIRN_CONFIG_INSTANTIATE_NUMBER(double)
CAIRN_CONFIG_INSTANTIATE_NUMBER(float)
CAIRN_CONFIG_INSTANTIATE_NUMBER(std::int32_t)
CAIRN_CONFIG_INSTANTIATE_NUMBER(std::int64_t)
CAIRN_CONFIG_INSTANTIATE_NUMBER(std::uint8_t)
CAIRN_CONFIG_INSTANTIATE_NUMBER(std::uint16_t)
CAIRN_CONFIG_INSTANTIATE_NUMBER(std::uint32_t)
CAIRN_CONFIG_INSTANTIATE_NUMBER(std::uint64_t)

#undef CAIRN_CONFIG_INSTANTIATE_NUMBER
#undef CAIRN_CONFIG_INSTANTIATE_SCALAR

}  // namespace cairn
