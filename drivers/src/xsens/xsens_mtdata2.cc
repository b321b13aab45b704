#include "cairn/drivers/xsens/xsens_mtdata2.h"

namespace cairn::drivers {

std::size_t xsens_value_size(XsensPrecision precision) {
  switch (precision) {
    case XsensPrecision::kFloat32: return 4;
    case XsensPrecision::kFp1220: return 4;
    case XsensPrecision::kFp1632: return 6;
    case XsensPrecision::kFloat64: return 8;
  }
  return 4;
}

const char* to_string(XsensPrecision precision) {
  switch (precision) {
    case XsensPrecision::kFloat32: return "Float32";
    case XsensPrecision::kFp1220: return "Fp1220";
    case XsensPrecision::kFp1632: return "Fp1632";
    case XsensPrecision::kFloat64: return "Float64";
  }
  return "unknown";
}

const char* to_string(XsensCoordinates coordinates) {
  switch (coordinates) {
    case XsensCoordinates::kEnu: return "ENU";
    case XsensCoordinates::kNed: return "NED";
    case XsensCoordinates::kNwu: return "NWU";
    case XsensCoordinates::kReserved: return "reserved";
  }
  return "unknown";
}

const char* xsens_data_id_name(std::uint16_t xdi) {
  switch (static_cast<XsensDataId>(xsens_data_type(xdi))) {
    case XsensDataId::kTemperature: return "Temperature";
    case XsensDataId::kUtcTime: return "UtcTime";
    case XsensDataId::kPacketCounter: return "PacketCounter";
    case XsensDataId::kItow: return "ITOW";
    case XsensDataId::kSampleTimeFine: return "SampleTimeFine";
    case XsensDataId::kSampleTimeCoarse: return "SampleTimeCoarse";
    case XsensDataId::kQuaternion: return "Quaternion";
    case XsensDataId::kRotationMatrix: return "RotationMatrix";
    case XsensDataId::kEulerAngles: return "EulerAngles";
    case XsensDataId::kBaroPressure: return "BaroPressure";
    case XsensDataId::kDeltaV: return "DeltaV";
    case XsensDataId::kAcceleration: return "Acceleration";
    case XsensDataId::kFreeAcceleration: return "FreeAcceleration";
    case XsensDataId::kAccelerationHr: return "AccelerationHR";
    case XsensDataId::kAltitudeEllipsoid: return "AltitudeEllipsoid";
    case XsensDataId::kPositionEcef: return "PositionEcef";
    case XsensDataId::kLatLon: return "LatLon";
    case XsensDataId::kGnssPvtData: return "GnssPvtData";
    case XsensDataId::kGnssSatInfo: return "GnssSatInfo";
    case XsensDataId::kRateOfTurn: return "RateOfTurn";
    case XsensDataId::kDeltaQ: return "DeltaQ";
    case XsensDataId::kRateOfTurnHr: return "RateOfTurnHR";
    case XsensDataId::kRawAccGyrMagTemp: return "RawAccGyrMagTemp";
    case XsensDataId::kMagneticField: return "MagneticField";
    case XsensDataId::kVelocityXyz: return "VelocityXYZ";
    case XsensDataId::kStatusByte: return "StatusByte";
    case XsensDataId::kStatusWord: return "StatusWord";
  }
  return nullptr;
}

}  // namespace cairn::drivers
