// Runs the `cairn` binary on a TI mmWave UART stream written by the test (frame encoder, with
// garbage and a truncated frame in the second case) and checks the JSON it writes.

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cairn/drivers/radar/ti_mmwave_frame_encoder.h"

namespace cairn::drivers {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  nlohmann::json json;
};

CliRun run_decode(const fs::path& input, const std::string& name) {
  const fs::path out = fs::path(CAIRN_BINARY_DIR) / "tests" / ("ti_mmwave_" + name + ".json");
  const fs::path log = fs::path(CAIRN_BINARY_DIR) / "tests" / ("ti_mmwave_" + name + ".log");
  const std::string cmd = std::string(CAIRN_BINARY_DIR) + "/tools/cli/cairn decode --sensor ti-mmwave '" + input.string() +
                          "' --json '" + out.string() + "' 2> '" + log.string() + "'";
  CliRun r;
  const int status = std::system(cmd.c_str());
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(out);
  if (in) r.json = nlohmann::json::parse(in, nullptr, false);
  return r;
}

TiMmwaveFrameContent frame(std::uint32_t number, std::size_t points) {
  TiMmwaveFrameContent c;
  c.frame_number = number;
  c.time_cpu_cycles = 1000 * number;
  for (std::size_t i = 0; i < points; ++i) {
    RadarDetection d;
    d.position_m = {0.5F * static_cast<float>(i), 3.0F + 0.25F * static_cast<float>(number), -0.125F};
    d.doppler_m_s = -0.5F + 0.0625F * static_cast<float>(i);
    d.snr_db = 10.0F + 0.1F * static_cast<float>(i);
    d.noise_db = -3.5F;
    c.detections.push_back(d);
  }
  c.range_profile.assign(256, 600);
  return c;
}

fs::path write_stream(const std::string& name, const std::vector<std::byte>& bytes) {
  const fs::path p = fs::path(CAIRN_BINARY_DIR) / "tests" / ("ti_mmwave_" + name + ".bin");
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return p;
}

TEST(DecodeTiMmwaveCli, WritesOneObjectPerFrameWithEveryDetection) {
  std::vector<std::byte> stream;
  for (std::uint32_t n = 0; n < 5; ++n) encode_ti_mmwave_frame(frame(n, 3 * n), stream);
  const CliRun r = run_decode(write_stream("clean", stream), "clean");
  ASSERT_EQ(r.exit_code, 0);
  ASSERT_TRUE(r.json.is_array());
  ASSERT_EQ(r.json.size(), 5U);
  for (std::uint32_t n = 0; n < 5; ++n) {
    const auto& f = r.json[n];
    EXPECT_EQ(f["frame_number"], n);
    EXPECT_EQ(f["time_cpu_cycles"], 1000 * n);
    EXPECT_EQ(f["num_detected_objects"], 3 * n);
    ASSERT_EQ(f["detections"].size(), 3 * n);
    for (std::size_t i = 0; i < 3 * n; ++i) {
      const auto& d = f["detections"][i];
      EXPECT_EQ(d["x"].get<double>(), 0.5 * static_cast<double>(i));
      EXPECT_EQ(d["y"].get<double>(), 3.0 + 0.25 * n);
      EXPECT_EQ(d["z"].get<double>(), -0.125);
      EXPECT_EQ(d["doppler"].get<double>(), -0.5 + 0.0625 * static_cast<double>(i));
      EXPECT_DOUBLE_EQ(d["snr_db"].get<double>(), 10.0 + 0.1 * static_cast<double>(i));
      EXPECT_EQ(d["noise_db"].get<double>(), -3.5);
    }
  }
}

TEST(DecodeTiMmwaveCli, SkipsGarbageAndTruncatedFramesAndExitsWithOne) {
  std::vector<std::byte> stream(13, std::byte{0x55});
  encode_ti_mmwave_frame(frame(1, 4), stream);
  std::vector<std::byte> lost;
  encode_ti_mmwave_frame(frame(2, 4), lost);
  stream.insert(stream.end(), lost.begin(), lost.begin() + 60);
  encode_ti_mmwave_frame(frame(3, 4), stream);
  const CliRun r = run_decode(write_stream("dirty", stream), "dirty");
  EXPECT_EQ(r.exit_code, 1);
  ASSERT_TRUE(r.json.is_array());
  ASSERT_EQ(r.json.size(), 2U);
  EXPECT_EQ(r.json[0]["frame_number"], 1);
  EXPECT_EQ(r.json[1]["frame_number"], 3);
}

TEST(DecodeTiMmwaveCli, RejectsCsvOutputWithExitCodeTwo) {
  std::vector<std::byte> stream;
  encode_ti_mmwave_frame(frame(1, 1), stream);
  const fs::path in = write_stream("csv", stream);
  const std::string cmd = std::string(CAIRN_BINARY_DIR) + "/tools/cli/cairn decode --sensor ti-mmwave '" + in.string() +
                          "' --csv /dev/null 2> /dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

}  // namespace
}  // namespace cairn::drivers
