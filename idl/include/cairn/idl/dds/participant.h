#pragma once
// A DomainParticipant on one DDS domain, with ROS 2's participant USER_DATA `enclave=<enclave>;` so
// ROS graph tools register it (dds.md §3). If `config` is not empty the domain is first created with
// that Cyclone configuration (a file:// URI or inline XML, the CYCLONEDDS_URI syntax); otherwise
// Cyclone's own (CYCLONEDDS_URI or defaults) applies. Several participants on the same domain in one
// process share the first one's configuration. Constructor throws std::runtime_error on failure.

#include <string>

#include <dds/dds.h>

namespace cairn::idl::dds {

struct ParticipantOptions {
  std::uint32_t domain_id = 0;
  std::string config;          // Cyclone config: "file:///path/cyclonedds.xml" or XML; empty: default
  std::string enclave = "/";   // ROS 2 security enclave name put in USER_DATA
};

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  dds_entity_t handle() const { return participant_; }
  std::uint32_t domain_id() const { return domain_id_; }

 private:
  dds_entity_t domain_ = 0;  // created by us (deleted last), or 0
  dds_entity_t participant_ = 0;
  std::uint32_t domain_id_ = 0;
};

}  // namespace cairn::idl::dds
