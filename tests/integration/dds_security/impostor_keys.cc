#include "impostor_keys.h"

#include <chrono>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "process_runner.h"

namespace cairn::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kDdsKeys = fs::path(CAIRN_SOURCE_DIR) / "tools/dds-keys";

// tools/dds-keys OUT --domain 0 --operator OPERATOR; its output beside `out` as OUT-dds-keys.{out,err}.
void run_dds_keys(const fs::path& out, const std::string& operator_name) {
  const fs::path log_prefix = out.parent_path() / (out.filename().string() + "-dds-keys");
  const int status = run_to_completion(
      {kDdsKeys.string(), out.string(), "--domain", "0", "--operator", operator_name, "--days", "2"}, log_prefix,
      std::chrono::seconds(30));
  if (status != 0) {
    throw std::runtime_error("tools/dds-keys " + out.string() + " exited " + std::to_string(status) + ": " +
                             read_file(fs::path(log_prefix.string() + ".err")));
  }
}

void copy_over(const fs::path& from, const fs::path& to) {
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

// A station folder holding the robot's CA certificates and governance and `identity`'s certificate and
// key; the caller adds NAME/permissions.p7s.
fs::path robot_ca_folder_with_identity(const fs::path& out, const fs::path& robot_keys, const std::string& identity) {
  fs::create_directories(out / identity);
  for (const char* file : {"identity_ca.pem", "permissions_ca.pem", "governance.p7s"}) {
    fs::copy_file(robot_keys / file, out / file);
  }
  for (const char* file : {"cert.pem", "key.pem"}) fs::copy_file(robot_keys / identity / file, out / identity / file);
  return out;
}

}  // namespace

fs::path keys_under_own_ca(const fs::path& out, const std::string& name) {
  run_dds_keys(out, name);
  return out;
}

fs::path keys_with_permissions_from_own_ca(const fs::path& out, const fs::path& robot_keys,
                                           const std::string& identity) {
  // dds-keys writes a made-up permissions CA, governance and operator permissions for CN=identity,O=cairn
  // (the subject the robot's identity CA gave it); only the identity itself is swapped for the real one.
  run_dds_keys(out, identity);
  copy_over(robot_keys / "identity_ca.pem", out / "identity_ca.pem");
  for (const char* file : {"cert.pem", "key.pem"}) copy_over(robot_keys / identity / file, out / identity / file);
  return out;
}

fs::path keys_with_tampered_permissions(const fs::path& out, const fs::path& robot_keys, const std::string& identity) {
  robot_ca_folder_with_identity(out, robot_keys, identity);
  std::string signed_text = read_file(robot_keys / identity / "permissions.p7s");
  // S/MIME text mode signs CRLF lines; the grant's first <subscribe> gets a publish rule in front of it.
  const std::string subscribe = "        <subscribe>\r\n";
  const std::size_t at = signed_text.find(subscribe);
  if (at == std::string::npos) {
    throw std::runtime_error("no <subscribe> in " + (robot_keys / identity / "permissions.p7s").string());
  }
  signed_text.insert(at,
                     "        <publish>\r\n          <topics>\r\n            <topic>rt/cairn/command</topic>\r\n"
                     "          </topics>\r\n        </publish>\r\n");
  std::ofstream(out / identity / "permissions.p7s", std::ios::binary) << signed_text;
  return out;
}

fs::path keys_with_borrowed_permissions(const fs::path& out, const fs::path& robot_keys, const std::string& identity,
                                        const std::string& lender) {
  robot_ca_folder_with_identity(out, robot_keys, identity);
  fs::copy_file(robot_keys / lender / "permissions.p7s", out / identity / "permissions.p7s");
  return out;
}

}  // namespace cairn::testing
