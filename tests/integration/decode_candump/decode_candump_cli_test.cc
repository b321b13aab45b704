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

fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("cairn_decode_candump_" + std::to_string(::getpid()) + "_" + name);
}

int run_decode(const fs::path& input, const fs::path& json, const fs::path& err) {
  const std::string command = std::string("'") + CAIRN_BINARY_DIR + "/tools/cli/cairn' decode --sensor candump '" +
                              input.string() + "' --json '" + json.string() + "' 2>'" + err.string() + "'";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DecodeCandumpCli, RealEscLogBecomesOneObjectPerFrame) {
  const fs::path log = fs::path(CAIRN_SHARED_DATA_DIR) / "candump-tetra-aero-drone" / "candump-2024-10-11_160637.log";
  if (!fs::exists(log)) GTEST_SKIP() << "missing " << log;
  const fs::path json = temp_path("real.json");
  const fs::path err = temp_path("real.err");
  ASSERT_EQ(run_decode(log, json, err), 0) << slurp(err);
  const nlohmann::json frames = nlohmann::json::parse(slurp(json));
  ASSERT_TRUE(frames.is_array());
  ASSERT_EQ(frames.size(), 16043U);  // SOURCE.md: 13 380 × 0x00D540A0 + 2 663 × 0x00D5A0C0
  std::size_t a0 = 0;
  std::size_t c0 = 0;
  for (const auto& f : frames) {
    EXPECT_TRUE(f["extended"].get<bool>());
    EXPECT_FALSE(f.contains("canopen")) << "29-bit ids are not CANopen";
    if (f["id"] == 0x00D540A0U) ++a0;
    if (f["id"] == 0x00D5A0C0U) ++c0;
  }
  EXPECT_EQ(a0, 13380U);
  EXPECT_EQ(c0, 2663U);
  // First line of the file, read with text tools: its fields must come through unchanged.
  std::ifstream in(log);
  std::string first_line;
  std::getline(in, first_line);
  const auto& first = frames[0];
  const std::string id_hex = first["id_hex"].get<std::string>();
  const std::string data = first["data"].get<std::string>();
  EXPECT_EQ(first_line.substr(first_line.find(' ') + 1), "can0 " + id_hex + "#" + data);
  EXPECT_EQ(first["interface"], "can0");
  const std::string stamp = first_line.substr(1, first_line.find(')') - 1);
  EXPECT_NEAR(first["time_s"].get<double>(), std::stod(stamp), 1e-6);
  fs::remove(json);
  fs::remove(err);
}

TEST(DecodeCandumpCli, CanopenFramesGetFunctionAndNode) {
  const fs::path log = temp_path("canopen.log");
  std::ofstream(log) << "(1700000000.000000) can0 080#\n"
                        "(1700000000.000400) can0 185#E803000010270000\n"
                        "(1700000000.000800) can0 705#05\n"
                        "(1700000000.001000) can0 20000004#0004000000000000\n"
                        "(1700000000.001100) can0 123##1112233\n";
  const fs::path json = temp_path("canopen.json");
  const fs::path err = temp_path("canopen.err");
  ASSERT_EQ(run_decode(log, json, err), 0) << slurp(err);
  const nlohmann::json frames = nlohmann::json::parse(slurp(json));
  ASSERT_EQ(frames.size(), 5U);
  EXPECT_EQ(frames[0]["canopen"]["function"], "SYNC");
  EXPECT_EQ(frames[1]["canopen"]["function"], "TPDO1");
  EXPECT_EQ(frames[1]["canopen"]["node_id"], 5);
  EXPECT_EQ(frames[1]["data"], "E803000010270000");
  EXPECT_EQ(frames[1]["time_ns"], 1700000000000400000LL);
  EXPECT_EQ(frames[2]["canopen"]["function"], "HEARTBEAT");
  EXPECT_EQ(frames[2]["canopen"]["nmt_state"], "operational");
  EXPECT_TRUE(frames[3]["error"].get<bool>());
  EXPECT_FALSE(frames[3].contains("canopen"));
  EXPECT_TRUE(frames[4]["fd"].get<bool>());
  EXPECT_EQ(frames[4]["fd_flags"], 1);
  EXPECT_EQ(frames[4]["data"], "112233");
  for (const auto& p : {log, json, err}) fs::remove(p);
}

TEST(DecodeCandumpCli, MalformedLineFailsNamingItsLine) {
  const fs::path log = temp_path("bad.log");
  std::ofstream(log) << "(1.000000) can0 123#11\n(2.000000) can0 12345#11\n";
  const fs::path json = temp_path("bad.json");
  const fs::path err = temp_path("bad.err");
  EXPECT_EQ(run_decode(log, json, err), 1);
  EXPECT_NE(slurp(err).find("line 2, column"), std::string::npos) << slurp(err);
  EXPECT_EQ(nlohmann::json::parse(slurp(json)).size(), 1U);
  for (const auto& p : {log, json, err}) fs::remove(p);
}

}  // namespace
