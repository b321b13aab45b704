// Golden tests on the real MTi-G-710 captures of xsens-mtdata2-einride (SOURCE.md there): every frame
// of every output.bin must match messages.golden byte for byte, and every decoded field must equal the
// xsens-go decode in output.golden exactly (values are compared as doubles parsed from the golden text,
// which holds the shortest round-trip form, so equality means bit-exact).

#include <bitset>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"
#include "cairn/drivers/xsens/xsens_output_configuration.h"
#include "xsens_test_support.h"

namespace cairn::drivers {
namespace {

using xsens_test::einride_dir;
using xsens_test::FrameCollector;
using xsens_test::read_file_bytes;
using xsens_test::to_hex;

struct GoldenField {
  std::string header;                                    // e.g. "Acceleration(Float32)"
  std::vector<std::pair<std::string, std::string>> lines;  // ("X", "-0.0173…") or ("", "43398")
};
using GoldenMessage = std::vector<GoldenField>;

std::vector<GoldenMessage> read_output_golden(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<GoldenMessage> messages;
  GoldenMessage current;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) {
      if (!current.empty()) messages.push_back(std::move(current));
      current.clear();
    } else if (line.rfind("  ", 0) == 0) {
      const std::string body = line.substr(2);
      const auto colon = body.find(':');
      if (current.empty()) continue;
      // "X:-1.2" (named) or a bare value such as "43398" / "2019-01-20T13:47:24.1219Z" (which has colons).
      const bool named = colon != std::string::npos && colon > 0 && std::isalpha(static_cast<unsigned char>(body[0])) &&
                         body.find('-') > colon;
      if (named) {
        current.back().lines.emplace_back(body.substr(0, colon), body.substr(colon + 1));
      } else {
        current.back().lines.emplace_back("", body);
      }
    } else {
      GoldenField f;
      f.header = line.substr(0, line.size() - (line.back() == ':' ? 1 : 0));
      current.push_back(std::move(f));
    }
  }
  if (!current.empty()) messages.push_back(std::move(current));
  return messages;
}

std::vector<std::string> read_lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) lines.push_back(line);
  }
  return lines;
}

// Go's RFC 3339 with nanoseconds, trailing zeros trimmed: 2019-01-20T13:47:24.1219Z.
std::string rfc3339(const XsensUtcTime& t) {
  char head[40];
  std::snprintf(head, sizeof(head), "%04u-%02u-%02uT%02u:%02u:%02u", unsigned{t.year}, unsigned{t.month},
                unsigned{t.day}, unsigned{t.hour}, unsigned{t.minute}, unsigned{t.second});
  std::string s = head;
  if (t.nanoseconds != 0) {
    char frac[16];
    std::snprintf(frac, sizeof(frac), ".%09u", t.nanoseconds);
    std::string f = frac;
    while (f.back() == '0') f.pop_back();
    s += f;
  }
  return s + "Z";
}

std::string base_name(const std::string& header) { return header.substr(0, header.find('(')); }

// xsens-go's "(EastNorthUp,Float32)" / "(FP1220)" suffix for an XDI.
std::string golden_suffix(std::uint16_t xdi, bool with_coordinates) {
  static const char* kPrecision[] = {"Float32", "FP1220", "FP1632", "Float64"};
  static const char* kCoordinates[] = {"EastNorthUp", "NorthEastDown", "NorthWestUp", "?"};
  std::string s = "(";
  if (with_coordinates) s += std::string(kCoordinates[(xdi >> 2) & 3]) + ",";
  return s + kPrecision[xdi & 3] + ")";
}

template <std::size_t N>
void expect_real(const GoldenField& g, const std::optional<XsensReal<N>>& field, const std::vector<std::string>& keys,
                 bool with_coordinates, const std::string& where) {
  ASSERT_TRUE(field.has_value()) << where << " " << g.header;
  EXPECT_EQ(g.header, base_name(g.header) + golden_suffix(field->xdi, with_coordinates)) << where;
  ASSERT_EQ(g.lines.size(), N) << where << " " << g.header;
  for (std::size_t i = 0; i < N; ++i) {
    EXPECT_EQ(g.lines[i].first, keys[i]) << where << " " << g.header;
    const double expected = std::strtod(g.lines[i].second.c_str(), nullptr);
    EXPECT_EQ((*field)[i], expected) << where << " " << g.header << " " << keys[i] << " golden " << g.lines[i].second;
  }
}

std::string golden_name_of(std::uint16_t xdi) {
  const std::string name = xsens_data_id_name(xdi);
  if (name == "UtcTime") return "UTCTime";
  if (name == "GnssPvtData") return "GNSSPVTData";
  return name;
}

void expect_pvt(const GoldenField& g, const XsensGnssPvt& p, const std::string& where) {
  const std::map<std::string, long long> ours{
      {"ITOW", p.itow_ms}, {"Year", p.year}, {"Month", p.month}, {"Day", p.day}, {"Hour", p.hour},
      {"Min", p.minute}, {"Sec", p.second}, {"Valid", p.valid}, {"TAcc", p.time_accuracy_ns}, {"Nano", p.nano_ns},
      {"FixType", p.fix_type}, {"Flags", p.flags}, {"NumSV", p.num_sv}, {"Reserved1", p.reserved1},
      {"Lon", p.lon_1e7_deg}, {"Lat", p.lat_1e7_deg}, {"Height", p.height_mm}, {"HMSL", p.height_msl_mm},
      {"HAcc", p.horizontal_accuracy_mm}, {"VAcc", p.vertical_accuracy_mm}, {"VelN", p.vel_n_mm_s},
      {"VelE", p.vel_e_mm_s}, {"VelD", p.vel_d_mm_s}, {"GSpeed", p.ground_speed_mm_s},
      {"HeadMot", p.heading_of_motion_1e5_deg}, {"SAcc", p.speed_accuracy_mm_s},
      {"HeadAcc", p.heading_accuracy_1e5_deg}, {"HeadVeh", p.heading_of_vehicle_1e5_deg}, {"GDOP", p.gdop},
      {"PDOP", p.pdop}, {"TDOP", p.tdop}, {"VDOP", p.vdop}, {"HDOP", p.hdop}, {"NDOP", p.ndop}, {"EDOP", p.edop}};
  EXPECT_EQ(g.lines.size(), ours.size()) << where;
  for (const auto& [key, value] : g.lines) {
    const auto it = ours.find(key);
    ASSERT_NE(it, ours.end()) << where << " GNSSPVTData field " << key;
    EXPECT_EQ(it->second, std::stoll(value)) << where << " GNSSPVTData " << key;
  }
}

void expect_field(const GoldenField& g, const XsensMtData2& m, const std::string& where) {
  const std::string name = base_name(g.header);
  const auto single = [&]() -> std::string {
    EXPECT_EQ(g.lines.size(), 1U) << where << " " << g.header;
    return g.lines.empty() ? std::string() : g.lines[0].second;
  };
  if (name == "PacketCounter") {
    ASSERT_TRUE(m.packet_counter) << where;
    EXPECT_EQ(std::to_string(*m.packet_counter), single()) << where;
  } else if (name == "SampleTimeFine") {
    ASSERT_TRUE(m.sample_time_fine) << where;
    EXPECT_EQ(std::to_string(*m.sample_time_fine), single()) << where;
  } else if (name == "UTCTime") {
    ASSERT_TRUE(m.utc_time) << where;
    EXPECT_EQ(rfc3339(*m.utc_time), single()) << where;
  } else if (name == "StatusWord") {
    ASSERT_TRUE(m.status_word) << where;
    EXPECT_EQ(std::bitset<32>(*m.status_word).to_string(), single()) << where;
  } else if (name == "StatusByte") {
    ASSERT_TRUE(m.status_byte) << where;
    EXPECT_EQ(std::bitset<8>(*m.status_byte).to_string(), single()) << where;
  } else if (name == "EulerAngles") {
    expect_real(g, m.euler_angles, {"X", "Y", "Z"}, true, where);
  } else if (name == "VelocityXYZ") {
    expect_real(g, m.velocity_xyz, {"X", "Y", "Z"}, true, where);
  } else if (name == "Acceleration") {
    expect_real(g, m.acceleration, {"X", "Y", "Z"}, false, where);
  } else if (name == "DeltaV") {
    expect_real(g, m.delta_v, {"X", "Y", "Z"}, false, where);
  } else if (name == "RateOfTurn") {
    expect_real(g, m.rate_of_turn, {"X", "Y", "Z"}, false, where);
  } else if (name == "DeltaQ") {
    expect_real(g, m.delta_q, {"Q0", "Q1", "Q2", "Q3"}, false, where);
  } else if (name == "LatLon") {
    expect_real(g, m.lat_lon, {"Lat", "Lon"}, false, where);
  } else if (name == "AltitudeEllipsoid") {
    expect_real(g, m.altitude_ellipsoid, {""}, false, where);
  } else if (name == "GNSSPVTData") {
    ASSERT_TRUE(m.gnss_pvt_data) << where;
    expect_pvt(g, *m.gnss_pvt_data, where);
  } else {
    ADD_FAILURE() << where << ": golden field " << g.header << " has no comparison";
  }
}

class EinrideCapture : public ::testing::TestWithParam<int> {
 protected:
  std::filesystem::path dir() const { return einride_dir() / std::to_string(GetParam()); }
  void SetUp() override {
    if (!std::filesystem::exists(dir() / "output.bin")) GTEST_SKIP() << "missing " << (dir() / "output.bin");
  }
};

TEST_P(EinrideCapture, EveryFrameMatchesMessagesGoldenWithNothingRejected) {
  const auto stream = read_file_bytes(dir() / "output.bin");
  const auto golden = read_lines(dir() / "messages.golden");
  XbusFrameParser parser;
  FrameCollector sink;
  parser.feed(stream, sink);
  parser.finish(sink);
  ASSERT_EQ(sink.frames.size(), golden.size());
  EXPECT_EQ(golden.size(), 100U);
  for (std::size_t i = 0; i < golden.size(); ++i) {
    EXPECT_EQ(to_hex(sink.frames[i].bytes), golden[i]) << "frame " << i;
    EXPECT_EQ(sink.frames[i].mid, 0x36);
  }
  EXPECT_EQ(parser.counters().total_rejected(), 0U);
  EXPECT_EQ(parser.counters().bytes_skipped, 0U);
  EXPECT_EQ(parser.counters().bytes_fed, stream.size());
}

TEST_P(EinrideCapture, EveryFieldOfEveryMessageEqualsOutputGolden) {
  const auto stream = read_file_bytes(dir() / "output.bin");
  const auto golden = read_output_golden(dir() / "output.golden");
  XbusFrameParser parser;
  FrameCollector sink;
  parser.feed(stream, sink);
  parser.finish(sink);
  ASSERT_EQ(sink.frames.size(), golden.size());
  std::size_t fields_compared = 0;
  for (std::size_t i = 0; i < golden.size(); ++i) {
    const std::string where = "set " + std::to_string(GetParam()) + " message " + std::to_string(i);
    XsensMtData2 m;
    const XsensMtData2Report report = decode_xsens_mtdata2(sink.frames[i].payload, m);
    EXPECT_TRUE(report.clean()) << where;
    // Same fields in the same (wire) order as xsens-go.
    ASSERT_EQ(m.packet_count, golden[i].size()) << where;
    for (std::size_t k = 0; k < golden[i].size(); ++k) {
      EXPECT_EQ(golden_name_of(m.order[k]), base_name(golden[i][k].header)) << where << " field " << k;
      expect_field(golden[i][k], m, where);
      ++fields_compared;
    }
    if (i > 0) {  // 100 Hz, consecutive counters (a cross-check of the capture itself)
      XsensMtData2 previous;
      (void)decode_xsens_mtdata2(sink.frames[i - 1].payload, previous);
      EXPECT_EQ(static_cast<std::uint16_t>(*previous.packet_counter + 1), *m.packet_counter) << where;
    }
  }
  EXPECT_GT(fields_compared, 900U);
}

std::string golden_config_name(std::uint16_t xdi) {
  const std::string name = golden_name_of(xdi);
  const bool coordinates = name == "EulerAngles" || name == "VelocityXYZ";
  const bool real = !(name == "PacketCounter" || name == "SampleTimeFine" || name == "UTCTime" ||
                      name == "StatusWord" || name == "StatusByte" || name == "GNSSPVTData");
  if (!real) return name;
  return name + golden_suffix(xdi, coordinates);
}

TEST_P(EinrideCapture, OutputConfigurationPayloadMatchesItsGolden) {
  const auto payload = read_file_bytes(dir() / "outputconfig.bin");
  const auto entries = parse_xsens_output_configuration(payload);
  ASSERT_TRUE(entries.has_value());
  const auto lines = read_lines(dir() / "outputconfig.golden");
  ASSERT_EQ(lines.size(), 2 * entries->size());
  for (std::size_t i = 0; i < entries->size(); ++i) {
    const XsensOutputEntry& e = (*entries)[i];
    EXPECT_EQ(lines[2 * i], golden_config_name(e.xdi) + ":") << i;
    const std::string rate = e.rate_hz == kXsensRateEveryMessage ? "  Max" : "  " + std::to_string(e.rate_hz) + " Hz";
    EXPECT_EQ(lines[2 * i + 1], rate) << i;
  }
  EXPECT_EQ(encode_xsens_output_configuration(*entries), payload);
}

INSTANTIATE_TEST_SUITE_P(Sets, EinrideCapture, ::testing::Values(1, 2, 3, 4));

}  // namespace
}  // namespace cairn::drivers
