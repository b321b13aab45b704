// Profile key can.candump_stream: a CAN source reads a `candump -L` line stream instead of SocketCAN;
// exactly one of interface and candump_stream, the error naming the key.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "cairn/daemon/profile.h"
#include "../support/test_profile.h"

namespace cairn::daemon {
namespace {

namespace fs = std::filesystem;

fs::path write_profile(const std::string& name, const std::string& can) {
  return cairn::testing::write_test_profile("cairn_profile_candump_stream", name,
                                            "description: \"test\"\nsources:\n"
                                            "  - name: tracks\n"
                                            "    device: canopen_track_encoders\n"
                                            "    can: " + can + "\n"
                                            "    expected_rate_hz: 320\n"
                                            "realtime: {enabled: false}\n");
}

TEST(ProfileCandumpStream, ReadsThePathAsTheCanTransport) {
  const RobotProfile p = load_robot_profile(write_profile("stream", "{candump_stream: /run/cairn/tracks.candump}"));
  const SourceOptions& s = p.sources[0];
  EXPECT_EQ(s.transport, TransportKind::kCan);
  EXPECT_TRUE(s.can.is_candump_stream());
  EXPECT_EQ(s.can.candump_stream_path, "/run/cairn/tracks.candump");
  EXPECT_TRUE(s.can.interface_name.empty());
  EXPECT_FALSE(s.can.fd_frames);
  const RobotProfile fd = load_robot_profile(write_profile("stream_fd", "{candump_stream: /run/t, fd_frames: true}"));
  EXPECT_TRUE(fd.sources[0].can.fd_frames);
}

TEST(ProfileCandumpStream, InterfaceAloneIsStillSocketCan) {
  const RobotProfile p = load_robot_profile(write_profile("interface", "{interface: can0}"));
  EXPECT_FALSE(p.sources[0].can.is_candump_stream());
  EXPECT_EQ(p.sources[0].can.interface_name, "can0");
}

TEST(ProfileCandumpStream, BothKeysAreRefusedAtTheLaterOne) {
  const std::string error =
      cairn::testing::profile_load_error(write_profile("both", "{interface: can0, candump_stream: /run/t}"));
  EXPECT_NE(error.find("has both 'interface' and 'candump_stream'"), std::string::npos) << error;
  EXPECT_NE(error.find("source 'tracks'"), std::string::npos) << error;
  EXPECT_NE(error.find(":5:"), std::string::npos) << "line of the can map: " << error;
  EXPECT_NE(error.find("exactly one of"), std::string::npos) << error;
}

TEST(ProfileCandumpStream, NeitherKeyIsRefused) {
  const std::string error = cairn::testing::profile_load_error(write_profile("neither", "{fd_frames: true}"));
  EXPECT_NE(error.find("has neither 'interface' nor 'candump_stream'"), std::string::npos) << error;
  EXPECT_NE(error.find("exactly one of"), std::string::npos) << error;
}

TEST(ProfileCandumpStream, RelativePathIsRefused) {
  const std::string error = cairn::testing::profile_load_error(write_profile("relative", "{candump_stream: tracks}"));
  EXPECT_NE(error.find("candump_stream"), std::string::npos) << error;
  EXPECT_NE(error.find("absolute path"), std::string::npos) << error;
}

}  // namespace
}  // namespace cairn::daemon
