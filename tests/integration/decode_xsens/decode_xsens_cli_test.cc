// Runs the real `cairn` binary: `cairn decode --sensor xsens output.bin --json OUT` on the einride MTi
// captures, and checks the JSON against the capture's golden decode (first message of set 1, the one of
// protocols.md §3.7) and the key naming of protocols.md §3.5.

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

const fs::path kCairn = fs::path(CAIRN_BINARY_DIR) / "tools" / "cli" / "cairn";
const fs::path kCaptures = fs::path(CAIRN_SHARED_DATA_DIR) / "xsens-mtdata2-einride";

struct CliRun {
  int exit_code = -1;
  std::string stdout_text, stderr_text;
};

class DecodeXsensCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kCaptures / "1" / "output.bin")) GTEST_SKIP() << "missing " << kCaptures;
    dir_ = fs::temp_directory_path() / ("cairn-decode-xsens-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    if (!dir_.empty()) fs::remove_all(dir_, ec);
  }

  CliRun run(const std::string& args) {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    std::string command = kCairn.string();
    command.append(" ").append(args).append(" >").append(out.string()).append(" 2>").append(err.string());
    CliRun r;
    const int status = std::system(command.c_str());
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.stdout_text = slurp(out);
    r.stderr_text = slurp(err);
    return r;
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  nlohmann::ordered_json decode(const fs::path& input, int expected_exit = 0) {
    const fs::path json = dir_ / "out.json";
    const CliRun r = run("decode --sensor xsens '" + input.string() + "' --json '" + json.string() + "'");
    EXPECT_EQ(r.exit_code, expected_exit) << r.stdout_text << r.stderr_text;
    std::ifstream in(json);
    return nlohmann::ordered_json::parse(in);
  }

  fs::path dir_;
};

TEST_F(DecodeXsensCli, WritesOneObjectPerMessageKeyedByDataIdentifierInWireOrder) {
  const auto messages = decode(kCaptures / "1" / "output.bin");
  ASSERT_TRUE(messages.is_array());
  ASSERT_EQ(messages.size(), 100U);
  const auto& first = messages[0];
  std::vector<std::string> keys;
  for (const auto& [key, value] : first.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"PacketCounter", "SampleTimeFine", "UtcTime", "StatusWord", "Acceleration",
                                            "DeltaV", "RateOfTurn", "DeltaQ"}));
  EXPECT_EQ(first["PacketCounter"], 43398);
  EXPECT_EQ(first["SampleTimeFine"], 51703123);
  EXPECT_EQ(first["StatusWord"], 0x01800007);
  EXPECT_EQ(first["UtcTime"]["ns"], 121900000);
  EXPECT_EQ(first["UtcTime"]["year"], 2019);
  EXPECT_EQ(first["UtcTime"]["flags"], 0x37);
  // Exact float32 values of output.golden (set 1, message 0).
  EXPECT_EQ(first["Acceleration"], nlohmann::json::parse("[-0.017374228686094284, -7.255744934082031, -1.209552526473999]"));
  EXPECT_EQ(first["RateOfTurn"],
            nlohmann::json::parse("[-0.002965700812637806, 0.0022035164292901754, 0.0017225710907950997]"));
  EXPECT_EQ(first["DeltaQ"].size(), 4U);
  EXPECT_EQ(first["DeltaQ"][0], 1.0000001192092896);
  // Message 1 carries the Euler angles (ENU, float32) as a flat roll/pitch/yaw array.
  EXPECT_EQ(messages[1]["EulerAngles"], nlohmann::json::parse("[-99.46182250976562, 0.13305406272411346, -179.1905975341797]"));
}

TEST_F(DecodeXsensCli, DecodesEveryCaptureCompletelyWithGnssRecords) {
  for (const int set : {1, 2, 3, 4}) {
    const auto messages = decode(kCaptures / std::to_string(set) / "output.bin");
    ASSERT_EQ(messages.size(), 100U) << set;
    std::size_t pvt = 0;
    for (std::size_t i = 0; i < messages.size(); ++i) {
      ASSERT_TRUE(messages[i].contains("PacketCounter")) << set << " " << i;
      if (i > 0) {
        EXPECT_EQ(messages[i]["PacketCounter"], messages[i - 1]["PacketCounter"].get<int>() + 1);
      }
      if (messages[i].contains("GnssPvtData")) {
        ++pvt;
        EXPECT_EQ(messages[i]["GnssPvtData"]["year"], 2019);
      }
      if (messages[i].contains("LatLon")) {
        EXPECT_EQ(messages[i]["LatLon"].size(), 2U);
        EXPECT_NEAR(messages[i]["LatLon"][0].get<double>(), 57.68, 0.01);
      }
      if (messages[i].contains("AltitudeEllipsoid")) {
        EXPECT_TRUE(messages[i]["AltitudeEllipsoid"].is_number());
      }
    }
    EXPECT_EQ(pvt, 4U) << set;  // GNSSPVTData at 4 Hz over 1 s
  }
  // Set 3 is fixed 16.32: the golden DeltaQ q0 of message 0 is 1 + 2^-32.
  const auto fp1632 = decode(kCaptures / "3" / "output.bin");
  EXPECT_EQ(fp1632[0]["DeltaQ"][0], 1.0000000002328306);
}

TEST_F(DecodeXsensCli, ReportsGarbageAndCorruptFramesWithExitCode1) {
  const fs::path original = kCaptures / "2" / "output.bin";
  std::string capture(fs::file_size(original), '\0');
  std::ifstream(original, std::ios::binary).read(capture.data(), static_cast<std::streamsize>(capture.size()));
  capture[200] = static_cast<char>(capture[200] ^ 0x40);  // breaks the checksum of the frame it is in
  const std::string bytes = std::string("\x01\xFA\xFF\x36", 4) + capture;
  const fs::path corrupt = dir_ / "corrupt.bin";
  std::ofstream(corrupt, std::ios::binary) << bytes;
  const auto messages = decode(corrupt, 1);
  EXPECT_EQ(messages.size(), 99U);
  const CliRun r = run("decode --sensor xsens '" + corrupt.string() + "' --json '" + (dir_ / "x.json").string() + "'");
  EXPECT_NE(r.stderr_text.find("rejected: bad checksum"), std::string::npos) << r.stderr_text;
}

TEST_F(DecodeXsensCli, RefusesOutputsOtherThanJson) {
  const CliRun r = run("decode --sensor xsens '" + (kCaptures / "1" / "output.bin").string() + "' --csv '" +
                    (dir_ / "x.csv").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.stderr_text.find("only --json"), std::string::npos);
}

}  // namespace
