#pragma once
// Robot-profile files for profile tests: written under the temp directory, loaded back, and the
// ConfigError text of a load that fails.

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "cairn/core/config_error.h"
#include "cairn/daemon/profile.h"

namespace cairn::testing {

// TMP/folder/name.yaml holding `text`.
inline std::filesystem::path write_test_profile(std::string_view folder, const std::string& name, const std::string& text) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  const std::filesystem::path path = dir / (name + ".yaml");
  std::ofstream(path) << text;
  return path;
}

// A profile with one Xsens IMU source (7 lines), then `sections`: the first line of `sections` is line 8.
inline std::string imu_only_profile(const std::string& sections) {
  return "description: \"test\"\nsources:\n  - name: imu\n    device: xsens_mti\n"
         "    serial: {device_path: /dev/ttyUSB0}\n    expected_rate_hz: 400\n"
         "realtime: {enabled: false}\n" +
         sections;
}

// The error text of loading `path`; empty if it loads.
inline std::string profile_load_error(const std::filesystem::path& path) {
  try {
    (void)daemon::load_robot_profile(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

}  // namespace cairn::testing
