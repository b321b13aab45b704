#include "decode_command.h"

#include <memory>

#include "commands.h"

namespace cairn::cli {
namespace {
int dispatch(const DecodeArguments& a) {
  if (a.sensor == "vlp16" || a.sensor == "vlp32c" || a.sensor == "hdl32e") return decode_velodyne(a);
  if (a.sensor == "ouster") return decode_ouster(a);
  if (a.sensor == "xsens") return decode_xsens(a);
  if (a.sensor == "candump") return decode_candump(a);
  if (a.sensor == "bgeigie") return decode_bgeigie(a);
  return decode_ti_mmwave(a);
}
}  // namespace

void add_decode_command(CLI::App& app, Action& run) {
  auto* cmd = app.add_subcommand("decode", "Show what a decoder makes of a capture (points, IMU samples, frames)");
  auto a = std::make_shared<DecodeArguments>();
  cmd->add_option("--sensor", a->sensor, "Decoder: vlp16, vlp32c, hdl32e, ouster, xsens, candump, ti-mmwave, bgeigie")
      ->required()
      ->check(CLI::IsMember({"vlp16", "vlp32c", "hdl32e", "ouster", "xsens", "candump", "ti-mmwave", "bgeigie"}));
  cmd->add_option("input", a->input, "pcap for lidars, raw byte stream for xsens and ti-mmwave, candump -l log, bGeigie log")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--metadata", a->metadata, "Ouster sensor metadata JSON")->check(CLI::ExistingFile);
  cmd->add_option("--calibration", a->calibration, "Velodyne calibration YAML (default: built-in table)")
      ->check(CLI::ExistingFile);
  auto* csv = cmd->add_option("--csv", a->csv,
                              "Write one row per point: x,y,z,intensity,ring,azimuth_deg,distance_m,time_s "
                              "(sensor frame, ROS axes)");
  auto* json = cmd->add_option("--json", a->json, "Write one JSON object per decoded message");
  auto* digest = cmd->add_flag("--ouster-digest", a->ouster_digest,
                               "Print per-field MD5 digests in the layout of Ouster's *_digest.json files");
  csv->excludes(json)->excludes(digest);
  json->excludes(digest);
  cmd->callback([a, &run, csv, json, digest] {
    if (csv->count() + json->count() + digest->count() == 0) {
      throw CLI::ValidationError("decode", "choose one output: --csv OUT, --json OUT or --ouster-digest");
    }
    run = [a] { return dispatch(*a); };
  });
}

}  // namespace cairn::cli
