// cairn-map-3d RECORDING.mcap --profile P --trajectory OUT.tum [--map-dir D] [--discrete] [--duration-s S]
//              [--reference GT.tum [--window-s 0.5]]
// The 3D mode of `cairn map` (tools/cli/map_3d.h) for the odometry benchmark (tools/bench/odometry-3d);
// with --reference it also prints the relative pose error of the written trajectory as one JSON line.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "cairn/mapping/evaluation/relative_pose_error.h"
#include "cairn/mapping/evaluation/tum_trajectory.h"
#include "map_3d.h"

int main(int argc, char** argv) {
  CLI::App app("3D lidar-inertial odometry of an MCAP raw recording");
  cairn::cli::Map3dArguments a;
  std::filesystem::path map_dir;
  std::string reference;
  double window_s = 0.5;
  app.add_option("recording", a.recording, "MCAP raw recording")->required()->check(CLI::ExistingFile);
  app.add_option("--profile", a.profile, "Robot profile of the recording")->required()->check(CLI::ExistingFile);
  app.add_option("--trajectory", a.trajectory, "Output TUM trajectory (T_local_base)")->required();
  auto* map = app.add_option("--map-dir", map_dir, "Write map.ply and summary.json here");
  cairn::cli::add_map_3d_options(app, a);
  app.add_flag("--quiet", a.quiet, "No summary line");
  app.add_option("--reference", reference, "Ground truth (TUM): print the RPE as JSON")->check(CLI::ExistingFile);
  app.add_option("--window-s", window_s, "RPE window")->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  if (map->count() > 0) a.map_dir = map_dir;
  if (const int rc = cairn::cli::run_map_3d(a); rc != 0 || reference.empty()) return rc;

  const auto est = cairn::mapping::read_tum_trajectory_file(a.trajectory.string());
  const auto ref = cairn::mapping::read_tum_trajectory_file(reference);
  if (!est || !ref) {
    fmt::print(stderr, "cairn-map-3d: cannot read {}\n", !est ? a.trajectory.string() : reference);
    return 1;
  }
  cairn::mapping::RelativePoseErrorOptions o;
  o.association.mode = cairn::mapping::TrajectoryAssociation::kByStamp;
  o.window_s = window_s;
  const auto e = cairn::mapping::relative_pose_error(*est, *ref, o);
  if (!e) {
    fmt::print(stderr, "cairn-map-3d: rpe: {}\n", e.error().message);
    return 1;
  }
  fmt::print("{{\"pairs\": {}, \"window_s\": {}, \"translation_m\": {{\"median\": {:.5f}, \"p95\": {:.5f}, \"max\": {:.5f}}}, "
             "\"rotation_deg\": {{\"median\": {:.4f}, \"p95\": {:.4f}, \"max\": {:.4f}}}}}\n",
             e->pairs, window_s, e->translation_m.median, e->translation_m.p95, e->translation_m.max,
             e->rotation_deg.median, e->rotation_deg.p95, e->rotation_deg.max);
  return 0;
}
