// cairnd with DDS Security (config/dds/cyclonedds-robot-secure.xml, keys from tools/dds-keys), against
// cairn-station as whole processes:
//  - a station with the operator's identity reads /cairn/status and commands the robot;
//  - a station without security sees nothing, and its command never reaches cairnd;
//  - a station with a valid identity whose permissions do not grant publishing rt/cairn/command reads
//    /cairn/status but cannot create the command writer, so cairnd receives nothing from it;
//  - stations whose own side lets them create the command writer, refused by cairnd itself: one under an
//    identity CA of its own, and one with a valid identity but permissions signed by a made-up CA;
//  - permissions edited after signing, or another participant's, stop the station's own start-up;
//  - a tcpdump capture of a secured session holds no plaintext topic data (skipped without tcpdump).
// The forged key folders come from impostor_keys.h.
// ctest runs this binary inside tests/netns-run (a network namespace with only lo, multicast on); the
// test refuses to start DDS if it sees any other interface.

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cairn/daemon/profile.h"
#include "../../support/loopback_namespace.h"
#include "impostor_keys.h"
#include "process_runner.h"
#include "wire_capture.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;

const fs::path kCairnd = fs::path(CAIRN_BINARY_DIR) / "tools/daemon/cairnd";
const fs::path kStation = fs::path(CAIRN_BINARY_DIR) / "tools/station/cairn-station";
const fs::path kDdsKeys = fs::path(CAIRN_SOURCE_DIR) / "tools/dds-keys";
const fs::path kLidarProfile = fs::path(CAIRN_SOURCE_DIR) / "tests/integration/daemon/profiles/lidar-only.yaml";
const fs::path kRobotSecureConfig = fs::path(CAIRN_SOURCE_DIR) / "config/dds/cyclonedds-robot-secure.xml";
const fs::path kStationSecureConfig = fs::path(CAIRN_SOURCE_DIR) / "config/dds/cyclonedds-station-secure.xml";
const fs::path kLoopbackConfig = fs::path(CAIRN_SOURCE_DIR) / "config/dds/cyclonedds-loopback.xml";
const fs::path kSecuredProfile = fs::path(CAIRN_SOURCE_DIR) / "config/profiles/vlp16-static-secured.yaml";

// The environment the secured Cyclone configurations read: keys folder, identity, and lo as the NIC.
std::map<std::string, std::string> secure_env(const fs::path& keys, const std::string& identity) {
  return {{"CAIRN_DDS_KEYS", keys.string()}, {"CAIRN_DDS_IDENTITY", identity}, {"CAIRN_DDS_INTERFACE", "lo"}};
}

// A secured robot on lo: keys in dir/keys (robot `robot`, operator `operator`, observer `observer`),
// cairnd running the lidar test profile with the secured outlet, its published samples in dir/sent.jsonl.
class SecuredRobot {
 public:
  explicit SecuredRobot(const std::string& name)
      : dir_(fresh_temp_dir(name)),
        keys_(dir_ / "keys"),
        keys_status_(run_to_completion({kDdsKeys.string(), keys_.string(), "--domain", "0", "--observer", "observer",
                                        "--days", "2"},
                                       dir_ / "dds-keys", 30s)) {
    const fs::path profile = dir_ / "dds-secured-lidar.yaml";
    std::ofstream(profile) << read_file(kLidarProfile) << "dds:\n  enabled: true\n  domain_id: 0\n  config_file: "
                           << kRobotSecureConfig.string() << "\n  status_period_s: 0.5\n  map_points_period_s: 0\n";
    if (keys_status_ != 0) return;
    cairnd_.emplace(std::vector<std::string>{kCairnd.string(), "--config", profile.string(), "--duration-s", "45",
                                             "--no-map", "--output-dir", (dir_ / "out").string(), "--dds-log",
                                             sent_log().string()},
                    secure_env(keys_, "robot"), dir_ / "cairnd");
  }

  int keys_status() const { return keys_status_; }
  const fs::path& dir() const { return dir_; }
  const fs::path& keys() const { return keys_; }
  fs::path sent_log() const { return dir_ / "sent.jsonl"; }

  // Stops cairnd (SIGTERM) and returns its exit status.
  std::optional<int> stop() {
    cairnd_->send_signal(SIGTERM);
    return cairnd_->wait_for(30s);
  }
  std::string cairnd_stderr() const { return cairnd_->stderr_text(); }

  // What cairnd logged as published on `topic`.
  std::vector<json> sent_on(const std::string& topic) const {
    std::vector<json> v;
    std::ifstream in(sent_log());
    for (std::string line; std::getline(in, line);) {
      if (line.empty()) continue;
      json j = json::parse(line);
      if (j.value("topic", "") == topic) v.push_back(std::move(j));
    }
    return v;
  }

 private:
  fs::path dir_;
  fs::path keys_;
  int keys_status_;
  std::optional<ChildProcess> cairnd_;
};

struct StationRun {
  std::optional<int> status;  // nullopt: still running after the deadline (then killed)
  std::string out;
  std::string err;
};

// Runs cairn-station with `args` (after the common options) and the extra environment `env`.
StationRun run_station(const fs::path& log_prefix, const fs::path& config, double timeout_s,
                       const std::vector<std::string>& args, const std::map<std::string, std::string>& env) {
  std::vector<std::string> argv = {kStation.string(), "--dds-config", config.string(), "--timeout-s",
                                   std::to_string(timeout_s)};
  argv.insert(argv.end(), args.begin(), args.end());
  StationRun run;
  {
    ChildProcess station(argv, env, log_prefix);
    run.status = station.wait_for(std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)) + 20s);
  }
  run.out = read_file(fs::path(log_prefix.string() + ".out"));
  run.err = read_file(fs::path(log_prefix.string() + ".err"));
  return run;
}

TEST(DdsSecurity, ShippedSecuredProfileSelectsTheSecuredRobotConfiguration) {
  const daemon::RobotProfile profile = daemon::load_robot_profile(kSecuredProfile);
  EXPECT_TRUE(profile.dds.enabled);
  EXPECT_EQ(fs::weakly_canonical(profile.dds.config_file), fs::weakly_canonical(kRobotSecureConfig));
  const std::string xml = read_file(profile.dds.config_file);
  for (const char* element : {"<Authentication>", "<AccessControl>", "<Cryptographic/>", "${CAIRN_DDS_KEYS}"}) {
    EXPECT_NE(xml.find(element), std::string::npos) << element;
  }
}

TEST(DdsSecurity, KeysScriptWritesOwnerOnlyPrivateKeysAndRefusesToOverwrite) {
  const fs::path dir = fresh_temp_dir("dds-keys");
  const fs::path keys = dir / "keys";
  ASSERT_EQ(run_to_completion({kDdsKeys.string(), keys.string(), "--robot", "rover", "--operator", "alice",
                               "--operator", "bob", "--days", "3"},
                              dir / "dds-keys", 30s),
            0)
      << read_file(dir / "dds-keys.err");
  for (const char* file : {"identity_ca.pem", "permissions_ca.pem", "governance.p7s"}) {
    EXPECT_TRUE(fs::is_regular_file(keys / file)) << file;
  }
  std::vector<fs::path> private_keys = {keys / "ca-private/identity_ca.key", keys / "ca-private/permissions_ca.key"};
  for (const char* name : {"rover", "alice", "bob"}) {
    for (const char* file : {"cert.pem", "key.pem", "permissions.p7s"}) {
      EXPECT_TRUE(fs::is_regular_file(keys / name / file)) << name << "/" << file;
    }
    private_keys.push_back(keys / name / "key.pem");
    // The grant names the certificate's subject.
    EXPECT_NE(read_file(keys / name / "permissions.xml").find(std::string("<subject_name>CN=") + name + ",O=cairn<"),
              std::string::npos)
        << name;
  }
  for (const fs::path& key : private_keys) {
    EXPECT_EQ(fs::status(key).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write) << key;
  }
  // Only the operators may publish commands; the robot is denied it before its publish-everything rule
  // (the first matching rule decides).
  const std::string robot = read_file(keys / "rover/permissions.xml");
  ASSERT_NE(robot.find("<topic>*</topic>"), std::string::npos) << robot;
  EXPECT_LT(robot.find("<deny_rule>"), robot.find("<topic>*</topic>")) << robot;
  EXPECT_NE(read_file(keys / "alice/permissions.xml").find("<topic>rt/cairn/command</topic>"), std::string::npos);
  EXPECT_EQ(run_to_completion({kDdsKeys.string(), keys.string()}, dir / "dds-keys-again", 30s), 2);
  EXPECT_EQ(run_to_completion({kDdsKeys.string(), (dir / "bad").string(), "--robot", "a b"}, dir / "dds-keys-bad", 30s),
            2);
}

TEST(DdsSecurity, OperatorStationReadsStatusAndCommandsTheSecuredRobot) {
  REQUIRE_LOOPBACK_NAMESPACE();
  SecuredRobot robot("dds-sec-operator");
  ASSERT_EQ(robot.keys_status(), 0) << read_file(robot.dir() / "dds-keys.err");
  const auto operator_env = secure_env(robot.keys(), "operator");
  const StationRun status =
      run_station(robot.dir() / "status", kStationSecureConfig, 15, {"status", "--once"}, operator_env);
  EXPECT_EQ(status.status, 0) << status.err;
  EXPECT_NE(status.out.find("source vlp16"), std::string::npos) << status.out;
  const StationRun command = run_station(robot.dir() / "command", kStationSecureConfig, 15,
                                         {"command", "set-mode", "--mode", "explore", "--sender", "op"}, operator_env);
  EXPECT_EQ(command.status, 0) << command.err;
  const StationRun after =
      run_station(robot.dir() / "status-after", kStationSecureConfig, 15, {"status", "--once"}, operator_env);
  EXPECT_NE(after.out.find("mode explore"), std::string::npos) << after.out;
  ASSERT_EQ(robot.stop(), 0) << robot.cairnd_stderr();

  const auto acks = robot.sent_on("rt/cairn/command_ack");
  ASSERT_FALSE(acks.empty());
  EXPECT_EQ(acks.front().at("result"), 0);  // ACCEPTED
  EXPECT_EQ(acks.front().at("mode"), "explore");
  EXPECT_NE(command.out.find("\"explore\""), std::string::npos) << command.out;
}

TEST(DdsSecurity, UnsecuredStationSeesNothingAndItsCommandIsNotReceived) {
  REQUIRE_LOOPBACK_NAMESPACE();
  SecuredRobot robot("dds-sec-unsecured");
  ASSERT_EQ(robot.keys_status(), 0) << read_file(robot.dir() / "dds-keys.err");
  // The robot is up and reachable for a participant that holds keys ...
  const StationRun secured = run_station(robot.dir() / "operator-status", kStationSecureConfig, 15,
                                         {"status", "--once"}, secure_env(robot.keys(), "operator"));
  ASSERT_EQ(secured.status, 0) << secured.err;
  // ... but one without security never matches it: no status, no command reader to write to.
  const StationRun status = run_station(robot.dir() / "status", kLoopbackConfig, 4, {"status", "--once"}, {});
  EXPECT_EQ(status.status, 3) << status.err;
  EXPECT_EQ(status.out.find("source vlp16"), std::string::npos) << status.out;
  const StationRun command =
      run_station(robot.dir() / "command", kLoopbackConfig, 4, {"command", "set-mode", "--mode", "explore"}, {});
  EXPECT_EQ(command.status, 3) << command.err;
  ASSERT_EQ(robot.stop(), 0) << robot.cairnd_stderr();
  EXPECT_TRUE(robot.sent_on("rt/cairn/command_ack").empty());
  EXPECT_FALSE(robot.sent_on("rt/cairn/status").empty());
}

TEST(DdsSecurity, AuthenticatedParticipantWithoutCommandPermissionCannotCommand) {
  REQUIRE_LOOPBACK_NAMESPACE();
  SecuredRobot robot("dds-sec-observer");
  ASSERT_EQ(robot.keys_status(), 0) << read_file(robot.dir() / "dds-keys.err");
  const auto observer_env = secure_env(robot.keys(), "observer");
  // A valid identity: the observer is authenticated and may read.
  const StationRun status =
      run_station(robot.dir() / "status", kStationSecureConfig, 15, {"status", "--once"}, observer_env);
  EXPECT_EQ(status.status, 0) << status.err;
  EXPECT_NE(status.out.find("source vlp16"), std::string::npos) << status.out;
  // Its own access control refuses the rt/cairn/command writer (DDS_RETCODE_NOT_ALLOWED_BY_SECURITY), so
  // cairn-station fails before anything is written.
  const StationRun command = run_station(robot.dir() / "command", kStationSecureConfig, 10,
                                         {"command", "set-mode", "--mode", "explore"}, observer_env);
  EXPECT_EQ(command.status, 1) << command.err;
  EXPECT_NE(command.err.find("writer on rt/cairn/command failed: Not Allowed By Security"), std::string::npos)
      << command.err;
  ASSERT_EQ(robot.stop(), 0) << robot.cairnd_stderr();
  EXPECT_TRUE(robot.sent_on("rt/cairn/command_ack").empty());
}

// After SecuredRobot::stop(): cairnd received, acknowledged and logged no command, and its mode stayed the
// default in every status it published.
void expect_robot_did_nothing(const SecuredRobot& robot) {
  const json summary = json::parse(read_file(robot.dir() / "out/summary.json"));
  EXPECT_EQ(summary["dds"]["commands_received"], 0) << summary["dds"].dump();
  EXPECT_EQ(summary["dds"]["acks_published"], 0) << summary["dds"].dump();
  EXPECT_TRUE(robot.sent_on("rt/cairn/command_ack").empty());
  const auto statuses = robot.sent_on("rt/cairn/status");
  EXPECT_FALSE(statuses.empty());
  for (const json& s : statuses) {
    EXPECT_EQ(s.at("mode"), "manual") << s.dump();
    EXPECT_EQ(s.at("paused"), false) << s.dump();
  }
  EXPECT_EQ(robot.cairnd_stderr().find("[info] command "), std::string::npos) << robot.cairnd_stderr();
}

// cairn-station's answer when its command writer exists but no cairnd reader ever matched it (exit 3);
// its own access control refusing the writer would be exit 1 instead.
constexpr const char* kNoRobotMatchedTheWriter = "no cairnd answered on rt/cairn/command within";

TEST(DdsSecurity, RobotRefusesAStationWhoseCertificateComesFromAnotherIdentityCa) {
  REQUIRE_LOOPBACK_NAMESPACE();
  SecuredRobot robot("dds-sec-foreign-ca");
  ASSERT_EQ(robot.keys_status(), 0) << read_file(robot.dir() / "dds-keys.err");
  const StationRun reachable = run_station(robot.dir() / "operator-status", kStationSecureConfig, 15,
                                           {"status", "--once"}, secure_env(robot.keys(), "operator"));
  ASSERT_EQ(reachable.status, 0) << reachable.err;
  // Cyclone begins the handshake from the participant with the lower GUID, and with the builtin PKI-DH
  // plugin the GUID starts with 47 bits of the SHA-256 of the certificate subject. CN=impostor,O=cairn
  // sorts below CN=robot,O=cairn (CN=operator does not), so the station sends its certificate first and
  // never gets to judge the robot's: the refusal asserted below is the robot's alone.
  const fs::path impostor = keys_under_own_ca(robot.dir() / "impostor-keys", "impostor");
  const auto impostor_env = secure_env(impostor, "impostor");
  const StationRun status =
      run_station(robot.dir() / "status", kStationSecureConfig, 4, {"status", "--once"}, impostor_env);
  EXPECT_EQ(status.status, 3) << status.err;
  EXPECT_EQ(status.out.find("source vlp16"), std::string::npos) << status.out;
  const StationRun command = run_station(robot.dir() / "command", kStationSecureConfig, 4,
                                         {"command", "set-mode", "--mode", "explore"}, impostor_env);
  EXPECT_EQ(command.status, 3) << command.err;
  EXPECT_NE(command.err.find(kNoRobotMatchedTheWriter), std::string::npos) << command.err;
  ASSERT_EQ(robot.stop(), 0) << robot.cairnd_stderr();
  EXPECT_NE(robot.cairnd_stderr().find("Begin handshake reply failed: Certificate not valid: error: unable to get "
                                       "local issuer certificate; subject: /CN=impostor/O=cairn"),
            std::string::npos)
      << robot.cairnd_stderr();
  expect_robot_did_nothing(robot);
}

TEST(DdsSecurity, RobotRefusesAValidIdentityWithPermissionsNotSignedByItsPermissionsCa) {
  REQUIRE_LOOPBACK_NAMESPACE();
  SecuredRobot robot("dds-sec-forged-permissions");
  ASSERT_EQ(robot.keys_status(), 0) << read_file(robot.dir() / "dds-keys.err");
  // With its real permissions the observer is authenticated and reads the robot ...
  const StationRun genuine = run_station(robot.dir() / "observer-status", kStationSecureConfig, 15,
                                         {"status", "--once"}, secure_env(robot.keys(), "observer"));
  ASSERT_EQ(genuine.status, 0) << genuine.err;
  // ... with the same certificate and forged operator permissions its own access control lets it create
  // the command writer (no "Not Allowed By Security", unlike the observer test above), but no robot
  // reader ever matches it.
  const fs::path forged = keys_with_permissions_from_own_ca(robot.dir() / "forged-keys", robot.keys(), "observer");
  const auto forged_env = secure_env(forged, "observer");
  const StationRun command = run_station(robot.dir() / "command", kStationSecureConfig, 4,
                                         {"command", "set-mode", "--mode", "explore"}, forged_env);
  EXPECT_EQ(command.status, 3) << command.err;
  EXPECT_NE(command.err.find(kNoRobotMatchedTheWriter), std::string::npos) << command.err;
  EXPECT_EQ(command.err.find("Not Allowed By Security"), std::string::npos) << command.err;
  const StationRun status =
      run_station(robot.dir() / "status", kStationSecureConfig, 4, {"status", "--once"}, forged_env);
  EXPECT_EQ(status.status, 3) << status.err;
  ASSERT_EQ(robot.stop(), 0) << robot.cairnd_stderr();
  // After authentication each side checks the other's signed permissions against its own permissions CA
  // (so the station also refuses the robot's); the robot logs its own refusal of the station's.
  const std::string robot_log = robot.cairnd_stderr();
  const std::size_t refusal = robot_log.find("Could not get remote participant");
  ASSERT_NE(refusal, std::string::npos) << robot_log;
  EXPECT_NE(robot_log.find("permissions from plugin: Failed to parse PKCS7 SMIME document", refusal), std::string::npos)
      << robot_log;
  expect_robot_did_nothing(robot);
}

TEST(DdsSecurity, StationWithTamperedOrBorrowedPermissionsDoesNotStart) {
  REQUIRE_LOOPBACK_NAMESPACE();
  const fs::path dir = fresh_temp_dir("dds-sec-tampered");
  const fs::path keys = dir / "keys";
  ASSERT_EQ(run_to_completion({kDdsKeys.string(), keys.string(), "--observer", "observer", "--days", "2"},
                              dir / "dds-keys", 30s),
            0)
      << read_file(dir / "dds-keys.err");
  // Forgeries that keep the real permissions CA never reach the wire: the station's own participant
  // checks its permissions at creation (exit 1, before any writer exists).
  const StationRun tampered =
      run_station(dir / "tampered", kStationSecureConfig, 4, {"command", "set-mode", "--mode", "explore"},
                  secure_env(keys_with_tampered_permissions(dir / "tampered-keys", keys, "observer"), "observer"));
  EXPECT_EQ(tampered.status, 1) << tampered.err;
  EXPECT_NE(tampered.err.find("validating local permissions"), std::string::npos) << tampered.err;
  EXPECT_NE(tampered.err.find("signature failure"), std::string::npos) << tampered.err;
  const StationRun borrowed = run_station(
      dir / "borrowed", kStationSecureConfig, 4, {"command", "set-mode", "--mode", "explore"},
      secure_env(keys_with_borrowed_permissions(dir / "borrowed-keys", keys, "observer", "operator"), "observer"));
  EXPECT_EQ(borrowed.status, 1) << borrowed.err;
  EXPECT_NE(borrowed.err.find("validating local permissions: Subject name is invalid"), std::string::npos)
      << borrowed.err;
}

TEST(DdsSecurity, CapturedSecuredSessionHasNoPlaintextTopicData) {
  REQUIRE_LOOPBACK_NAMESPACE();
  const std::optional<fs::path> tcpdump = tcpdump_path();
  if (!tcpdump) GTEST_SKIP() << "tcpdump is not installed (Debian package tcpdump)";
  LoopbackCapture capture(*tcpdump, fresh_temp_dir("dds-sec-capture"));
  SecuredRobot robot("dds-sec-wire");
  ASSERT_EQ(robot.keys_status(), 0) << read_file(robot.dir() / "dds-keys.err");
  const auto operator_env = secure_env(robot.keys(), "operator");
  const StationRun command = run_station(robot.dir() / "command", kStationSecureConfig, 15,
                                         {"command", "set-mode", "--mode", "explore"}, operator_env);
  ASSERT_EQ(command.status, 0) << command.err;
  const StationRun status =
      run_station(robot.dir() / "status", kStationSecureConfig, 15, {"status", "--once"}, operator_env);
  ASSERT_EQ(status.status, 0) << status.err;
  // What the station printed crossed the wire: profile name, source name and mode in /cairn/status.
  ASSERT_NE(status.out.find("cairnd dds-secured-lidar"), std::string::npos) << status.out;
  ASSERT_NE(status.out.find("source vlp16"), std::string::npos) << status.out;
  ASSERT_NE(status.out.find("mode explore"), std::string::npos) << status.out;
  ASSERT_EQ(robot.stop(), 0) << robot.cairnd_stderr();
  const std::string wire = capture.stop();
  // The capture holds the session: participant announcements stay readable, as DDS Security requires.
  EXPECT_NE(wire.find("__ProcessName"), std::string::npos) << capture.log();
  EXPECT_NE(wire.find("cairnd"), std::string::npos) << capture.log();
  // Sample data, type names and topic names of the secured topics are not. (rt/cairn/command is not
  // searched for: the handshake carries each side's signed permissions document, which names it.)
  for (const char* plaintext : {"dds-secured-lidar", "vlp16", "explore", "manual", "cairn_msgs", "CommandAck",
                                "rt/cairn/status", "rt/cairn/command_ack", "rt/points"}) {
    EXPECT_EQ(wire.find(plaintext), std::string::npos) << plaintext;
  }
}

}  // namespace
}  // namespace cairn::testing
