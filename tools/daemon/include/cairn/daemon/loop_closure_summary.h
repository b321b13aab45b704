#pragma once
// The `loop_closure` object of cairnd's summary.json and of `cairn map --map-dir`'s summary.json:
// what GlobalSlam3d did (submaps, searches, accepted loop closures, optimisations, their CPU time).

#include <nlohmann/json.hpp>

#include "cairn/mapping/slam3d/global_slam_3d.h"

namespace cairn::daemon {

nlohmann::json loop_closure_summary_json(const mapping::GlobalSlam3dStatistics& statistics);

}  // namespace cairn::daemon
