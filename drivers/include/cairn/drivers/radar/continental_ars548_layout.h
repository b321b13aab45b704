#pragma once
// Byte layout of the ARS548 detection list (see continental_ars548.h) as data: offsets from the
// start of the UDP payload, every field big-endian. Offsets are cumulative sums of the field widths
// in wire order, checked by static_asserts against the total payload size.

#include <cstddef>

namespace cairn::drivers::ars548_layout {

inline constexpr std::size_t kHeaderBytes = 8;
inline constexpr std::size_t kServiceIdOffset = 0;   // u16
inline constexpr std::size_t kMethodIdOffset = 2;    // u16
inline constexpr std::size_t kLengthOffset = 4;      // u32, bytes after the 8-byte header

inline constexpr unsigned kDetectionListMethod = 336;
inline constexpr unsigned kObjectListMethod = 329;
inline constexpr unsigned kSensorStatusMethod = 380;
inline constexpr unsigned kFilterStatusMethod = 396;
inline constexpr std::size_t kDetectionListBytes = 35336;
inline constexpr std::size_t kObjectListBytes = 9401;
inline constexpr std::size_t kSensorStatusBytes = 84;
inline constexpr std::size_t kFilterStatusBytes = 330;

// Detection list, after the 8-byte header and the 8-byte SOME/IP client/session/version block.
inline constexpr std::size_t kE2eCrc = 16;              // u64
inline constexpr std::size_t kE2eLength = 24;           // u32
inline constexpr std::size_t kE2eSequence = 28;         // u32
inline constexpr std::size_t kE2eDataId = 32;           // u32
inline constexpr std::size_t kTimestampNs = 36;         // u32
inline constexpr std::size_t kTimestampS = 40;          // u32
inline constexpr std::size_t kSyncStatus = 44;          // u8
inline constexpr std::size_t kEventDataQualifier = 45;  // u32
inline constexpr std::size_t kExtendedQualifier = 49;   // u8
inline constexpr std::size_t kOriginInvalidFlags = 50;  // u16
inline constexpr std::size_t kOriginFloats = 52;        // 12 × f32: x, x_std, y, y_std, z, z_std, roll, roll_std, pitch, pitch_std, yaw, yaw_std
inline constexpr std::size_t kListInvalidFlags = 100;   // u8
inline constexpr std::size_t kDetections = 101;         // 800 × 44 B
inline constexpr std::size_t kMaxDetections = 800;
inline constexpr std::size_t kDetectionBytes = 44;
inline constexpr std::size_t kRadVelDomainMin = kDetections + kMaxDetections * kDetectionBytes;  // f32
inline constexpr std::size_t kRadVelDomainMax = kRadVelDomainMin + 4;                           // f32
inline constexpr std::size_t kNumberOfDetections = kRadVelDomainMax + 4;                        // u32
inline constexpr std::size_t kAlignmentAzimuth = kNumberOfDetections + 4;                       // f32
inline constexpr std::size_t kAlignmentElevation = kAlignmentAzimuth + 4;                       // f32
inline constexpr std::size_t kAlignmentStatus = kAlignmentElevation + 4;                        // u8
inline constexpr std::size_t kReservedBytes = 14;
static_assert(kOriginFloats + 12 * 4 == kListInvalidFlags);
static_assert(kAlignmentStatus + 1 + kReservedBytes == kDetectionListBytes);

// One 44-byte detection slot, offsets within the slot.
enum class FieldType { kF32, kU8, kI8, kU16 };
struct DetectionField {
  const char* name;
  std::size_t offset;
  FieldType type;
};
inline constexpr DetectionField kDetectionFields[] = {
    {"azimuth_angle", 0, FieldType::kF32},      {"azimuth_angle_std", 4, FieldType::kF32},
    {"invalid_flags", 8, FieldType::kU8},        {"elevation_angle", 9, FieldType::kF32},
    {"elevation_angle_std", 13, FieldType::kF32}, {"range", 17, FieldType::kF32},
    {"range_std", 21, FieldType::kF32},          {"range_rate", 25, FieldType::kF32},
    {"range_rate_std", 29, FieldType::kF32},     {"rcs", 33, FieldType::kI8},
    {"measurement_id", 34, FieldType::kU16},     {"positive_predictive_value", 36, FieldType::kU8},
    {"classification", 37, FieldType::kU8},      {"multi_target_probability", 38, FieldType::kU8},
    {"object_id", 39, FieldType::kU16},          {"ambiguity_flag", 41, FieldType::kU8},
    {"sort_index", 42, FieldType::kU16},
};
inline constexpr std::size_t width(FieldType t) { return t == FieldType::kF32 ? 4 : t == FieldType::kU16 ? 2 : 1; }
inline constexpr bool fields_are_contiguous() {
  std::size_t next = 0;
  for (const DetectionField& f : kDetectionFields) {
    if (f.offset != next) return false;
    next += width(f.type);
  }
  return next == kDetectionBytes;
}
static_assert(fields_are_contiguous());

}  // namespace cairn::drivers::ars548_layout
