#include "cairn/daemon/loop_closure_summary.h"

namespace cairn::daemon {

nlohmann::json loop_closure_summary_json(const mapping::GlobalSlam3dStatistics& s) {
  return {{"sweeps", s.sweeps},
          {"submaps", s.submaps},
          {"searches", s.searches},
          {"accepted", s.accepted},
          {"failed_searches", s.failed_searches},
          {"dropped_searches", s.dropped_searches},
          {"matchers_built", s.matchers_built},
          {"matcher_memory_bytes", s.matcher_memory_bytes},
          {"optimizations", s.optimizations},
          {"failed_optimizations", s.failed_optimizations},
          {"search_cpu_s", s.search_cpu_s},
          {"optimization_s", s.optimization_s},
          {"loaded_sweeps", s.loaded_sweeps},
          {"localization_sweeps", s.localization_sweeps},
          {"localization_searched_sweeps", s.localization_searched_sweeps},
          {"localization_matched_sweeps", s.localization_matched_sweeps},
          {"relocalizations", s.relocalizations},
          {"global_searches", s.global_searches},
          {"global_fixes", s.global_fixes},
          {"global_ambiguous", s.global_ambiguous},
          {"global_search_cpu_s", s.global_search_cpu_s}};
}

nlohmann::json loop_closure_summary_json(const mapping::GlobalSlam3dStatistics& statistics,
                                         const GlobalSlam3dStateFiles& state) {
  nlohmann::json j = loop_closure_summary_json(statistics);
  j["state"] = {{"loaded", state.loaded.string()},
                {"mode", state.loaded.empty() ? "new" : state.localized ? "localization" : "continued"},
                {"load_s", state.load_s},
                {"skipped_sweeps", state.skipped_sweeps},
                {"saved", state.save_errors == 0 ? state.saved.string() : ""},
                {"save_requested", state.saved.string()},
                {"saved_bytes", state.saved_bytes},
                {"save_s", state.save_s},
                {"save_errors", state.save_errors},
                {"save_error", state.save_error}};
  return j;
}

}  // namespace cairn::daemon
