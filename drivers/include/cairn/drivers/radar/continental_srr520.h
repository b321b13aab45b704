#pragma once
// Continental SRR520 short-range radar detection lists (RDI "near" and "HRR" scans) from its CAN-FD
// frames. Layout as implemented by TIER IV nebula (continental_srr520.hpp / _decoder.cpp, read for
// this work; Continental's interface specification was not available), all big-endian:
//   header frame (id 900 near / 1100 HRR): u32 internal time stamp µs, u32 global time s, u32 ns,
//     u8 sync status, u8 signal status, u8 sequence counter, u32 cycle counter,
//     u16 v_ambiguous (×0.003051851 − 100 m/s), u16 max range (×0.1 m), u16 number of detections;
//   element frames (id 901 near / 1101 HRR): 10 detections of 6 bytes (bit fields, MSB first, see
//     kSrr520DetectionBits), then u8 reserved ×2, u8 message counter, u8 sequence counter.
// Header frames are 32 bytes, element frames 64 (as in nebula's test bag); shorter frames are
// accepted as long as the fields used are present (element counters are then not checked).
//
// Pure: no I/O, no exceptions. The assembler is single-threaded, one per radar.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cairn/core/measurements.h"
#include "cairn/core/time.h"

namespace cairn::drivers {

inline constexpr std::uint32_t kSrr520NearHeaderId = 900;
inline constexpr std::uint32_t kSrr520NearElementId = 901;
inline constexpr std::uint32_t kSrr520HrrHeaderId = 1100;
inline constexpr std::uint32_t kSrr520HrrElementId = 1101;
inline constexpr std::size_t kSrr520HeaderMinBytes = 25;   // through number_of_detections
inline constexpr std::size_t kSrr520ElementMinBytes = 60;  // 10 fragments
inline constexpr std::size_t kSrr520FragmentBytes = 6;
inline constexpr std::size_t kSrr520FragmentsPerElement = 10;
inline constexpr std::size_t kSrr520MaxNearDetections = 500;  // 50 element frames
inline constexpr std::size_t kSrr520MaxHrrDetections = 200;   // 20 element frames

// One bit field of a 48-bit detection fragment: value = scale × raw + offset.
struct Srr520BitField {
  const char* name;
  unsigned first_bit;  // 0 = MSB of byte 0
  unsigned bits;
  double scale;
  double offset;
};
inline constexpr Srr520BitField kSrr520DetectionBits[] = {
    {"range", 0, 12, 0.024420024, 0.0},
    {"azimuth_angle", 12, 9, 0.006159986, -1.570796327},
    {"range_rate", 21, 11, 0.014662757, -15.0},
    {"rcs", 32, 7, 0.476190476, -40.0},
    {"pdh00", 39, 1, 100.0, 0.0},
    {"pdh01", 40, 1, 100.0, 0.0},
    {"pdh02", 41, 1, 100.0, 0.0},
    {"pdh03", 42, 1, 100.0, 0.0},
    {"pdh04", 43, 1, 100.0, 0.0},
    {"snr", 44, 4, 1.7, 11.0},
};

struct Srr520Detection {
  float range_m = 0;
  float azimuth_angle_rad = 0;
  float range_rate_m_s = 0;
  float rcs_dbsm = 0;
  std::array<std::uint8_t, 5> pdh_percent{};  // pdh00..pdh04: 0 or 100
  float snr_db = 0;
};

struct Srr520DetectionList {
  bool near = true;  // near scan (900/901) or HRR scan (1100/1101)
  std::uint32_t internal_time_stamp_us = 0;
  std::uint32_t global_time_s = 0;
  std::uint32_t global_time_ns = 0;
  std::uint8_t global_time_sync_status = 0;
  std::uint8_t signal_status = 0;
  std::uint8_t sequence_counter = 0;
  std::uint32_t cycle_counter = 0;
  float v_ambiguous_m_s = 0;
  float max_range_m = 0;
  std::uint16_t number_of_detections = 0;
  std::vector<Srr520Detection> detections;
};

struct Srr520Counters {
  std::uint64_t lists = 0;              // completed detection lists
  std::uint64_t ignored_frames = 0;     // other CAN ids (objects, status, sync, ...)
  std::uint64_t short_frames = 0;       // header/element shorter than the fields used
  std::uint64_t too_many_detections = 0;  // header announces more than the scan can hold
  std::uint64_t unused_elements = 0;    // element frames after the list completed (the radar always
                                        // sends all 50 / 20 frames; not an error)
  std::uint64_t orphan_elements = 0;    // element frame without a header (or of another scan)
  std::uint64_t counter_mismatches = 0; // element sequence/message counter disagrees (64-byte frames)
  std::uint64_t incomplete_lists = 0;   // a new header arrived before the previous list completed
};

class Srr520DetectionAssembler {
 public:
  // Feeds one CAN-FD frame. Returns the completed list when this frame completes one (valid until
  // the next call), else nullptr.
  const Srr520DetectionList* push(std::uint32_t can_id, std::span<const std::byte> payload);
  const Srr520Counters& counters() const { return counters_; }

 private:
  Srr520DetectionList list_;
  bool pending_ = false;
  bool completed_ = false;  // list_ completed; its remaining element frames are unused
  std::size_t next_message_ = 0;
  Srr520Counters counters_;
};

// Decodes one 6-byte fragment (exposed for tests and the fuzzer).
Srr520Detection decode_srr520_fragment(std::span<const std::byte, kSrr520FragmentBytes> fragment);

// Detections → RadarDetections in the sensor frame (x forward, y left, z up; the SRR520 measures no
// elevation, so z = 0): x = r cos(az), y = r sin(az); doppler = range rate; snr_db = SNR; noise NaN.
void continental_srr520_to_radar_detections(const Srr520DetectionList& list, Time receive_time, RadarDetections& out);

}  // namespace cairn::drivers
