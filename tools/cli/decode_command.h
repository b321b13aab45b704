#pragma once
// `cairn decode --sensor S INPUT [--metadata JSON] [--calibration FILE] (--csv OUT | --json OUT |
// --ouster-digest)`: shows what a decoder makes of a capture. One function per sensor family, each in
// its own decode_<family>.cc; this header is their shared contract.

#include <filesystem>
#include <optional>
#include <string>

namespace cairn::cli {

struct DecodeArguments {
  std::string sensor;                                // vlp16, vlp32c, hdl32e, ouster, xsens, candump, ti-mmwave, bgeigie
  std::filesystem::path input;                       // pcap (lidars), raw byte stream (xsens, ti-mmwave), candump or bGeigie log
  std::optional<std::filesystem::path> metadata;     // Ouster metadata JSON
  std::optional<std::filesystem::path> calibration;  // Velodyne calibration YAML
  std::optional<std::filesystem::path> csv;          // one row per point: x,y,z,intensity,ring,azimuth_deg,distance_m,time_s
  std::optional<std::filesystem::path> json;         // one object per message (xsens, candump, ti-mmwave, bgeigie)
  bool ouster_digest = false;                        // print the *_digest.json structure on stdout
};

// Each returns the exit code: 0 on success, 1 when the input could not be decoded completely (after
// printing the reason on stderr), 2 for an option the sensor does not support.
int decode_velodyne(const DecodeArguments& a);
int decode_ouster(const DecodeArguments& a);
int decode_xsens(const DecodeArguments& a);
int decode_candump(const DecodeArguments& a);
int decode_ti_mmwave(const DecodeArguments& a);
int decode_bgeigie(const DecodeArguments& a);

}  // namespace cairn::cli
