#include "cairn/core/config_reader.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace cairn {
namespace {

enum class Overflow { kDropOldest, kNeverDrop };

struct Sample {
  std::string name;
  std::uint16_t port = 0;
  std::string bind_address;
  double rate_hz = 0.0;
  double tilt_deg = 0.0;
  bool critical = true;
  Overflow overflow = Overflow::kDropOldest;
  std::array<double, 3> translation_m{};
  std::uint32_t depth = 0;
  std::vector<std::string> source_names;
  std::vector<double> source_rates_hz;
};

// A small schema exercising every getter kind; the same one for every case below.
Sample read_sample(ConfigMap root) {
  Sample s;
  s.name = root.required<std::string>("name");
  ConfigMap udp = root.required_map("udp");
  s.port = udp.required<std::uint16_t>("port", {1, 65535});
  s.bind_address = udp.optional<std::string>("bind_address", "0.0.0.0");
  s.rate_hz = root.optional<double>("rate_hz", 10.0, {0.0, 1000.0, true});
  s.tilt_deg = root.optional<double>("tilt_deg", 0.0, {0.0, 90.0});
  s.critical = root.optional<bool>("critical", true);
  s.overflow = root.optional_enum<Overflow>(
      "overflow", Overflow::kDropOldest, {{"drop_oldest", Overflow::kDropOldest}, {"never_drop", Overflow::kNeverDrop}});
  s.translation_m = root.optional_array<double, 3>("translation_m", {0.0, 0.0, 0.0});
  s.depth = root.optional<std::uint32_t>("depth", 1024U, {1U, 1U << 20});
  for (ConfigMap source : root.optional_map_list("sources")) {
    s.source_names.push_back(source.required<std::string>("name"));
    s.source_rates_hz.push_back(source.optional<double>("expected_rate_hz", 0.0, {0.0, 1.0e6}));
  }
  root.finish();
  return s;
}

Sample load(const std::string& text) { return read_sample(ConfigMap::load_string(text, "test.yaml")); }

// Loads text expecting a ConfigError; returns it (a default one with line 0 if nothing was thrown).
ConfigError load_error(const std::string& text) {
  try {
    load(text);
  } catch (const ConfigError& error) {
    return error;
  }
  ADD_FAILURE() << "no ConfigError for:\n" << text;
  return ConfigError(ConfigMark{"", 0, 0}, "");
}

#define EXPECT_CONFIG_ERROR(text, line_, column_, message_part, expected_part)         \
  do {                                                                                 \
    const ConfigError error = load_error(text);                                        \
    EXPECT_EQ(error.file(), "test.yaml");                                              \
    EXPECT_EQ(error.line(), line_) << error.what();                                    \
    EXPECT_EQ(error.column(), column_) << error.what();                                \
    EXPECT_NE(error.message().find(message_part), std::string::npos) << error.what();  \
    EXPECT_NE(error.expected().find(expected_part), std::string::npos) << error.what(); \
  } while (false)

TEST(ConfigReader, ReadsValuesAndAppliesDefaults) {
  const Sample s = load(
      "name: lidar\n"
      "udp: {port: 2368}\n"
      "tilt_deg: 45\n"
      "overflow: never_drop\n"
      "translation_m: [0.1, -2, 3e-1]\n"
      "sources:\n"
      "  - name: a\n"
      "    expected_rate_hz: 754\n"
      "  - {name: b}\n");
  EXPECT_EQ(s.name, "lidar");
  EXPECT_EQ(s.port, 2368);
  EXPECT_EQ(s.bind_address, "0.0.0.0");
  EXPECT_DOUBLE_EQ(s.rate_hz, 10.0);
  EXPECT_DOUBLE_EQ(s.tilt_deg, 45.0);
  EXPECT_TRUE(s.critical);
  EXPECT_EQ(s.overflow, Overflow::kNeverDrop);
  EXPECT_DOUBLE_EQ(s.translation_m[0], 0.1);
  EXPECT_DOUBLE_EQ(s.translation_m[1], -2.0);
  EXPECT_DOUBLE_EQ(s.translation_m[2], 0.3);
  EXPECT_EQ(s.depth, 1024U);
  ASSERT_EQ(s.source_names.size(), 2U);
  EXPECT_EQ(s.source_names[1], "b");
  EXPECT_DOUBLE_EQ(s.source_rates_hz[0], 754.0);
  EXPECT_DOUBLE_EQ(s.source_rates_hz[1], 0.0);
}

TEST(ConfigReader, WhatIsFileLineColumnMessageAndExpectedForm) {
  const ConfigError error = load_error("name: a\nudp: {port: 1}\nbogus: 3\n");
  EXPECT_STREQ(error.what(),
               "test.yaml:3:1: unknown key 'bogus' at the top level; expected one of: name, udp, rate_hz, "
               "tilt_deg, critical, overflow, translation_m, depth, sources");
}

TEST(ConfigReader, RejectsUnknownKeyInListElementWithItsPath) {
  EXPECT_CONFIG_ERROR(
      "name: a\n"
      "udp: {port: 1}\n"
      "sources:\n"
      "  - name: x\n"
      "  - name: y\n"
      "    rate: 5\n",
      6, 5, "unknown key 'rate' in sources[1]", "one of: name, expected_rate_hz");
}

TEST(ConfigReader, RejectsUnknownKeyInSubMapFromTopLevelFinish) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1, bind: 0.0.0.0}\n", 2, 16, "unknown key 'bind' in udp",
                      "one of: port, bind_address");
}

TEST(ConfigReader, UnknownKeyWithOtherUnitSuffixNamesTheRightKey) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\ntilt_rad: 0.7\n", 3, 1,
                      "unknown key 'tilt_rad' at the top level: this key is in degrees, write 'tilt_deg'", "tilt_deg");
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\nrate: 5\n", 3, 1, "this key is in hertz, write 'rate_hz'", "rate_hz");
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\ntranslation: [0, 0, 0]\n", 3, 1,
                      "this key is in metres, write 'translation_m'", "translation_m");
}

TEST(ConfigReader, UnknownKeyNearTypoSuggestsKey) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\ncritcal: true\n", 3, 1, "did you mean 'critical'?", "critical");
}

TEST(ConfigReader, SimilarKeyHintComparesStemsAndUnits) {
  EXPECT_EQ(similar_key_hint("max_range", {"min_range_m", "max_range_m"}), "this key is in metres, write 'max_range_m'");
  EXPECT_EQ(similar_key_hint("period_ms", {"period_s"}), "this key is in seconds, write 'period_s'");
  EXPECT_EQ(similar_key_hint("depth_bytes", {"depth"}), "this key takes no unit suffix, write 'depth'");
  EXPECT_EQ(similar_key_hint("devise", {"name", "device"}), "did you mean 'device'?");
  EXPECT_EQ(similar_key_hint("colour", {"name", "device"}), "");
}

TEST(ConfigReader, RejectsQuotedStringForNumber) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: \"2368\"}\n", 2, 13,
                      "wrong type for 'port' in udp: got the quoted string \"2368\" (remove the quotes)", "an integer in [1, 65535]");
}

TEST(ConfigReader, RejectsNumberWithUnitText) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\ntilt_deg: 45deg\n", 3, 11,
                      "got '45deg' (write the bare number: the unit is part of the key name)",
                      "a number in [0, 90] degrees");
}

TEST(ConfigReader, RejectsBooleanForNumber) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\nrate_hz: true\n", 3, 10, "wrong type for 'rate_hz': got the boolean true",
                      "a number in (0, 1000] Hz");
}

TEST(ConfigReader, RejectsMapWhereScalarExpected) {
  EXPECT_CONFIG_ERROR("name:\n  first: a\nudp: {port: 1}\n", 2, 3, "wrong type for 'name': got a map", "a string");
}

TEST(ConfigReader, RejectsScalarWhereMapExpected) {
  EXPECT_CONFIG_ERROR("name: a\nudp: 2368\n", 2, 6, "wrong type for 'udp': got '2368'", "a map");
}

TEST(ConfigReader, RejectsMissingRequiredKeyAtMapPosition) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {bind_address: 10.0.0.1}\n", 2, 6, "missing required key 'port' in udp",
                      "a key 'port' with an integer in [1, 65535]");
  EXPECT_CONFIG_ERROR("# a comment\n\nudp:\n  port: 1\n", 3, 1, "missing required key 'name'", "a string");
}

TEST(ConfigReader, RejectsKeyWithoutValueAtTheKey) {
  EXPECT_CONFIG_ERROR("name:\nudp: {port: 1}\n", 1, 1, "missing value for 'name'", "a string");
}

TEST(ConfigReader, RejectsOutOfRangeValueNamingRangeAndUnit) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\ntilt_deg: 120\n", 3, 11, "value 120 for 'tilt_deg' is out of range",
                      "a number in [0, 90] degrees");
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\nrate_hz: 0\n", 3, 10, "value 0 for 'rate_hz' is out of range",
                      "a number in (0, 1000] Hz");
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 70000}\n", 2, 13, "value 70000 for 'port' in udp is out of range",
                      "an integer in [1, 65535]");
}

TEST(ConfigReader, RejectsBadEnumValueListingAllowedNames) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\noverflow: keep_all\n", 3, 11, "bad value 'keep_all' for 'overflow'",
                      "one of: drop_oldest, never_drop");
}

TEST(ConfigReader, RejectsDuplicateKeyAtSecondOccurrence) {
  EXPECT_CONFIG_ERROR(
      "name: a\n"
      "udp:\n"
      "  port: 2368\n"
      "  port: 8308\n",
      4, 3, "duplicate key 'port' in udp (first written at line 3)", "each key at most once");
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\nname: b\n", 3, 1, "duplicate key 'name'", "each key at most once");
}

TEST(ConfigReader, RejectsFloatForInteger) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 2368.5}\n", 2, 13,
                      "'port' in udp must be an integer, got the fractional number 2368.5", "an integer in [1, 65535]");
}

TEST(ConfigReader, RejectsNegativeForUnsigned) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\ndepth: -5\n", 3, 8, "negative value -5 for 'depth'",
                      "an integer in [1, 1048576]");
}

TEST(ConfigReader, RejectsWrongVectorLengthAtTheList) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\ntranslation_m: [1, 2]\n", 3, 16,
                      "wrong length for 'translation_m': got 2 values", "a list of 3 values, each a number in metres");
}

TEST(ConfigReader, RejectsWrongElementTypeAtTheElement) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\ntranslation_m: [1, x, 3]\n", 3, 20,
                      "wrong type for element 1 of 'translation_m': got 'x'", "a number in metres");
}

TEST(ConfigReader, RejectsYesNoAsBoolean) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\ncritical: yes\n", 3, 11, "only true and false are booleans here",
                      "true or false");
}

TEST(ConfigReader, ReportsYamlSyntaxErrorWithParserPosition) {
  // yaml-cpp reports the unterminated flow list where the next mapping key breaks it.
  EXPECT_CONFIG_ERROR("name: a\nudp: [1, 2\ntilt_deg: 3\n", 3, 9, "YAML syntax error: end of sequence flow not found",
                      "valid YAML");
  EXPECT_CONFIG_ERROR("name: a\n  udp: 1\n", 2, 6, "YAML syntax error", "valid YAML");
}

TEST(ConfigReader, RejectsEmptyFileAtStart) {
  EXPECT_CONFIG_ERROR("", 1, 1, "the file is empty", "a map of keys at the top level");
  EXPECT_CONFIG_ERROR("# only a comment\n\n", 1, 1, "the file is empty", "a map of keys at the top level");
}

TEST(ConfigReader, RejectsTopLevelThatIsNotAMap) {
  EXPECT_CONFIG_ERROR("- name: a\n- name: b\n", 1, 1, "the top level is a list", "a map of keys at the top level");
  EXPECT_CONFIG_ERROR("just text\n", 1, 1, "the top level is 'just text'", "a map of keys at the top level");
}

TEST(ConfigReader, RejectsSecondDocument) {
  EXPECT_CONFIG_ERROR("name: a\nudp: {port: 1}\n---\nname: b\n", 4, 1, "more than one YAML document", "a single document");
}

TEST(ConfigReader, RejectsUnreadableFileAtStart) {
  try {
    ConfigMap::load_file("does/not/exist.yaml");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& error) {
    EXPECT_EQ(error.file(), "does/not/exist.yaml");
    EXPECT_EQ(error.line(), 1);
    EXPECT_EQ(error.column(), 1);
    EXPECT_NE(error.message().find("cannot open"), std::string::npos);
  }
}

TEST(ConfigReader, FailAtPointsAtTheValue) {
  ConfigMap root = ConfigMap::load_string("a: 1\nb:\n  c: [1, 2]\n", "x.yaml");
  ConfigMap b = root.required_map("b");
  try {
    b.fail_at("c", "custom problem", "something else");
    FAIL() << "no ConfigError";
  } catch (const ConfigError& error) {
    EXPECT_STREQ(error.what(), "x.yaml:3:6: custom problem; expected something else");
  }
  EXPECT_EQ(b.key_mark("c").line, 3);
  EXPECT_EQ(b.key_mark("c").column, 3);
  EXPECT_EQ(b.path(), "b");
  EXPECT_EQ(b.describe("c"), "'c' in b");
}

}  // namespace
}  // namespace cairn
