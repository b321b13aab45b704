#pragma once
// Key folders for ground stations that try to get past a secured cairnd, for the DDS Security tests.
// Each function writes a folder laid out like tools/dds-keys output (identity_ca.pem, permissions_ca.pem,
// governance.p7s, NAME/{cert.pem,key.pem,permissions.p7s}), so config/dds/cyclonedds-station-secure.xml
// loads it with CAIRN_DDS_KEYS=<folder> and CAIRN_DDS_IDENTITY=NAME. `out` must not exist yet.
// `robot_keys` is the robot's own tools/dds-keys folder. All of them throw std::runtime_error (with
// tools/dds-keys' stderr) when a step fails. Test-only helper.

#include <filesystem>
#include <string>

namespace cairn::testing {

// A complete, self-consistent setup that owes nothing to the robot: tools/dds-keys into `out` with
// `name` as an operator (its own identity CA, permissions CA and governance; permissions granting
// publish on rt/cairn/command, signed by its own permissions CA).
std::filesystem::path keys_under_own_ca(const std::filesystem::path& out, const std::string& name);

// The valid certificate and key of `identity` from `robot_keys` (issued by the robot's identity CA),
// with operator permissions (publish rt/cairn/command) for that subject signed by a permissions CA made
// up for the purpose. The folder's permissions_ca.pem and governance.p7s are the made-up CA's, so the
// station's own access control accepts the forgery and creates the command writer.
std::filesystem::path keys_with_permissions_from_own_ca(const std::filesystem::path& out,
                                                        const std::filesystem::path& robot_keys,
                                                        const std::string& identity);

// `identity` from `robot_keys` with the robot's CAs and governance, and its own permissions.p7s edited
// after signing to add publish on rt/cairn/command (the S/MIME signature no longer matches).
std::filesystem::path keys_with_tampered_permissions(const std::filesystem::path& out,
                                                     const std::filesystem::path& robot_keys,
                                                     const std::string& identity);

// `identity` from `robot_keys` with the robot's CAs and governance, presenting `lender`'s validly
// signed permissions (which name `lender`'s subject, not `identity`'s).
std::filesystem::path keys_with_borrowed_permissions(const std::filesystem::path& out,
                                                     const std::filesystem::path& robot_keys,
                                                     const std::string& identity, const std::string& lender);

}  // namespace cairn::testing
