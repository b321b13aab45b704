// `cairn decode --sensor bgeigie LOG --json OUT` on the real Safecast logs: one object per reading,
// the values of the file's lines, and damaged lines reported without losing the good ones.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct Decoded {
  int exit_code = -1;
  nlohmann::json readings;
  std::string stderr_text;
};

Decoded decode(const fs::path& log) {
  const fs::path base = fs::temp_directory_path() / ("cairn_decode_bgeigie_" + std::to_string(::getpid()) + "_" +
                                                     log.stem().string());
  const fs::path json = base.string() + ".json";
  const fs::path err = base.string() + ".err";
  const std::string command = std::string("'") + CAIRN_BINARY_DIR + "/tools/cli/cairn' decode --sensor bgeigie '" +
                              log.string() + "' --json '" + json.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  Decoded out;
  out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::stringstream text;
  text << std::ifstream(err).rdbuf();
  out.stderr_text = text.str();
  std::ifstream j(json);
  if (j) out.readings = nlohmann::json::parse(j, nullptr, false);
  fs::remove(json);
  fs::remove(err);
  return out;
}

fs::path fixture(const char* name) { return fs::path(CAIRN_SHARED_DATA_DIR) / "radiation-safecast-bgeigie" / name; }

TEST(DecodeBgeigieCli, RealLogBecomesOneObjectPerReading) {
  if (!fs::exists(fixture("bgeigie_nyc.log"))) GTEST_SKIP() << "missing " << fixture("bgeigie_nyc.log");
  const Decoded d = decode(fixture("bgeigie_nyc.log"));
  ASSERT_EQ(d.exit_code, 0) << d.stderr_text;
  ASSERT_TRUE(d.readings.is_array());
  ASSERT_EQ(d.readings.size(), 29U);  // grep -c '^\$'
  // The last line of the file, read by eye:
  // $BMRDD,028,2011-12-08T18:17:41Z,39,1,97,A,4141.8347,N,07355.3557,W,640.1,A,1.4,1*49
  const nlohmann::json& last = d.readings.back();
  EXPECT_EQ(last["line"], 31);
  EXPECT_EQ(last["model"], "M");
  EXPECT_EQ(last["device_id"], 28);
  EXPECT_EQ(last["time_ns"], 1323368261LL * 1'000'000'000LL);
  EXPECT_EQ(last["cpm"], 39);
  EXPECT_EQ(last["counts_5s"], 1);
  EXPECT_EQ(last["total_counts"], 97);
  EXPECT_TRUE(last["cpm_valid"].get<bool>());
  EXPECT_NEAR(last["dose_rate_usv_h"].get<double>(), 39.0 / 334.0, 1e-12);
  EXPECT_NEAR(last["latitude_deg"].get<double>(), 41.0 + 41.8347 / 60.0, 1e-9);
  EXPECT_NEAR(last["longitude_deg"].get<double>(), -(73.0 + 55.3557 / 60.0), 1e-9);
  EXPECT_NE(d.stderr_text.find("29 readings from 31 lines (2 comments, 0 malformed)"), std::string::npos) << d.stderr_text;
}

TEST(DecodeBgeigieCli, DamagedLinesAreReportedAndTheGoodOnesKept) {
  if (!fs::exists(fixture("malformed_bgeigie.log"))) GTEST_SKIP() << "missing fixtures";
  const Decoded d = decode(fixture("malformed_bgeigie.log"));
  EXPECT_EQ(d.exit_code, 1);
  ASSERT_TRUE(d.readings.is_array());
  EXPECT_EQ(d.readings.size(), 6U);
  EXPECT_NE(d.stderr_text.find("line 6, column"), std::string::npos) << d.stderr_text;
  EXPECT_NE(d.stderr_text.find("4 malformed"), std::string::npos) << d.stderr_text;
}

}  // namespace
