// Every scenario in tools/sim/scenarios loads, runs 1 s and records the expected channels at their
// rates (as `cairn record-info` would list them); a seed makes a run bit-for-bit repeatable; the scenario
// reader is strict.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cairn/core/config_error.h"
#include "cairn/core/mcap_reader.h"
#include "cairn/drivers/dosimeter/bgeigie_log_line.h"
#include "cairn/sim/scenario.h"
#include "cairn/sim/simulation.h"

namespace cairn::sim {
namespace {

const std::filesystem::path kScenarios = std::filesystem::path(CAIRN_SOURCE_DIR) / "tools/sim/scenarios";

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("cairn_sim_test_" + std::to_string(::getpid()) + "_" + name);
}

std::string read_all(const std::filesystem::path& p) {
  std::string bytes(std::filesystem::file_size(p), '\0');
  std::ifstream in(p, std::ios::binary);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

TEST(Scenarios, EveryScenarioRunsOneSecondAndRecordsTheExpectedChannels) {
  std::size_t count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(kScenarios)) {
    if (entry.path().extension() != ".yaml") continue;
    ++count;
    SCOPED_TRACE(entry.path().filename().string());
    const Scenario scenario = load_scenario(entry.path());
    SimulationOptions options;
    options.duration_s = 1.0;
    Simulation sim(scenario, options);
    const auto out = temp_file(scenario.name + ".mcap");
    sim.record(out);
    McapReader reader(out);
    std::map<std::uint16_t, std::string> topics;
    for (const McapChannel& c : reader.channels()) topics[c.id] = c.topic;
    std::map<std::string, std::size_t> counts;
    const McapReadResult r = reader.read_messages([&](const McapMessageView& m) {
      ++counts[topics[m.channel_id]];
      return true;
    });
    EXPECT_TRUE(r.complete) << r.error;
    if (scenario.ouster.enabled) {
      EXPECT_EQ(counts["/" + scenario.ouster.source + "/data"], 640U);  // 1024x10, 16 columns per packet
      if (!scenario.ouster.imu_source.empty()) {
        EXPECT_EQ(counts["/" + scenario.ouster.imu_source + "/imu"], 100U);
      }
    } else {
      EXPECT_EQ(counts["/vlp16/data"], 754U);
      EXPECT_EQ(counts["/vlp16/position"], 1U);
    }
    EXPECT_EQ(counts["/imu/data"], 400U);
    EXPECT_EQ(counts["/tracks/data"], 100U * 3U + 10U * 2U);  // SYNC + 2 TPDOs per 10 ms, heartbeats
    EXPECT_EQ(counts["/radar/data"], 10U);
    EXPECT_EQ(counts["/dosimeter/data"], 0U);  // its first line comes at 5 s
    std::filesystem::remove(out);
  }
  EXPECT_EQ(count, 9U);
}

// The workshop's dosimeter: a bGeigie line every 5 s on its serial channel, which cairn's parser reads.
TEST(Scenarios, WorkshopRecordsDosimeterLinesTheParserReads) {
  const Scenario scenario = load_scenario(kScenarios / "workshop-radiation.yaml");
  ASSERT_TRUE(scenario.dosimeter.enabled);
  ASSERT_EQ(scenario.dosimeter.sources.size(), 1U);
  SimulationOptions options;
  options.duration_s = 11.0;
  Simulation sim(scenario, options);
  const auto out = temp_file("workshop-dosimeter.mcap");
  sim.record(out);
  McapReader reader(out);
  std::map<std::uint16_t, std::string> topics;
  for (const McapChannel& c : reader.channels()) topics[c.id] = c.topic;
  std::vector<drivers::BgeigieReading> readings;
  const McapReadResult r = reader.read_messages([&](const McapMessageView& m) {
    if (topics[m.channel_id] != "/dosimeter/data") return true;
    std::string line(reinterpret_cast<const char*>(m.data.data()), m.data.size());
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    const Result<drivers::BgeigieLine> parsed = drivers::parse_bgeigie_line(line, readings.size() + 1);
    EXPECT_TRUE(parsed) << parsed.error().message;
    if (parsed) readings.push_back(parsed->reading);
    return true;
  });
  EXPECT_TRUE(r.complete) << r.error;
  ASSERT_EQ(readings.size(), 2U);  // at 5 and 10 s
  EXPECT_EQ(readings[1].total_counts, readings[0].total_counts + readings[1].counts_in_5_s);
  std::filesystem::remove(out);
}

TEST(Scenarios, SameSeedGivesIdenticalRecordingsAndAnotherSeedDiffers) {
  const Scenario scenario = load_scenario(kScenarios / "woodpile.yaml");
  auto run = [&](std::uint64_t seed, const std::string& name) {
    SimulationOptions options;
    options.duration_s = 0.5;
    options.seed = seed;
    Simulation sim(scenario, options);
    const auto out = temp_file(name);
    sim.record(out);
    std::string bytes = read_all(out);
    std::filesystem::remove(out);
    return bytes;
  };
  const std::string a = run(42, "a.mcap");
  const std::string b = run(42, "b.mcap");
  const std::string c = run(43, "c.mcap");
  ASSERT_GT(a.size(), 100000U);
  EXPECT_TRUE(a == b) << "same seed, different bytes";
  EXPECT_FALSE(a == c) << "different seeds, same bytes";
}

TEST(Scenarios, UnknownKeyIsAnErrorNamingFileAndLine) {
  const auto file = temp_file("bad.yaml");
  {
    std::ofstream out(file);
    out << "profile: x.yaml\nrobot:\n  start_m: [0, 0]\n  tilt_rad: 3\nsensors: {}\n";
  }
  try {
    (void)load_scenario(file);
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("tilt_rad"), std::string::npos) << what;
    EXPECT_NE(what.find(":4:"), std::string::npos) << what;
  }
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace cairn::sim
