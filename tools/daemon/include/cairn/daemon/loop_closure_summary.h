#pragma once
// The `loop_closure` object of cairnd's summary.json and of `cairn map --map-dir`'s summary.json:
// what GlobalSlam3d did (submaps, searches, accepted loop closures, optimisations, their CPU time, the
// loaded state and localisation counts), and in cairnd the state files it loaded and saved.

#include <cstdint>
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "cairn/mapping/slam3d/global_slam_3d.h"

namespace cairn::daemon {

// The state files of one cairnd run (loop_closure.load_state / save_state).
struct GlobalSlam3dStateFiles {
  std::filesystem::path loaded;      // empty: started with an empty map
  bool localized = false;            // the loaded map was frozen and the run localised in it
  double load_s = 0.0;               // wall time of GlobalSlam3d::load
  std::uint64_t skipped_sweeps = 0;  // continued mapping: registered sweeps already in the loaded graph
  std::filesystem::path saved;       // save_state; empty: not asked
  std::uintmax_t saved_bytes = 0;    // size of the written file
  double save_s = 0.0;               // wall time of GlobalSlam3d::save
  std::uint64_t save_errors = 0;     // 1 when the save failed (the file is then left as it was)
  std::string save_error;            // its reason
};

nlohmann::json loop_closure_summary_json(const mapping::GlobalSlam3dStatistics& statistics);
// The above plus a "state" object (paths, sizes, times, save errors).
nlohmann::json loop_closure_summary_json(const mapping::GlobalSlam3dStatistics& statistics,
                                         const GlobalSlam3dStateFiles& state);

}  // namespace cairn::daemon
