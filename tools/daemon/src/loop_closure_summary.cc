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
          {"optimization_s", s.optimization_s}};
}

}  // namespace cairn::daemon
