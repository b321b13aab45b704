#!/usr/bin/env bash
# Simulation speed: simulated seconds per wall second of cairn-sim on one core, per scenario.
# Usage: tools/bench/sim_speed.sh BUILD_DIR [DURATION_S] [SCENARIO...]
# Prints "scenario  simulated_s  wall_s  x_real_time" (median of 3 runs) for each scenario.
# SCENARIO may be NAME:2048x10 for an Ouster scenario (e.g. ouster-room:2048x10): the run then uses a
# copy of the scenario in that mode with a copy of its profile naming config/ouster/sim-os0-128-MODE.json.
set -euo pipefail
build=${1:?usage: sim_speed.sh BUILD_DIR [DURATION_S] [SCENARIO...]}
duration=${2:-20}
shift $(( $# >= 2 ? 2 : 1 ))
here=$(cd "$(dirname "$0")/../.." && pwd)
sim="$build/tools/sim/cairn-sim"
[ -x "$sim" ] || { echo "no $sim (build the cairn-sim target)" >&2; exit 1; }
scenarios=("$@")
[ ${#scenarios[@]} -gt 0 ] || scenarios=(ramps)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-20s %10s %8s %12s\n' scenario simulated_s wall_s x_real_time
for s in "${scenarios[@]}"; do
  file="$here/tools/sim/scenarios/${s%%:*}.yaml"
  if [[ "$s" == *:* ]]; then
    mode=${s##*:}
    profile=$(sed -n 's/^profile: *//p' "$file")
    sed "s|metadata_path: .*|metadata_path: $here/config/ouster/sim-os0-128-$mode.json|" \
      "$(dirname "$file")/$profile" > "$tmp/profile-$mode.yaml"
    sed "s|^profile: .*|profile: $tmp/profile-$mode.yaml|; s|mode: [0-9]*x[0-9]*|mode: $mode|" "$file" \
      > "$tmp/scenario-$mode.yaml"
    file="$tmp/scenario-$mode.yaml"
  fi
  walls=()
  for run in 1 2 3; do
    start=$(date +%s.%N)
    taskset -c 0 "$sim" "$file" --duration "$duration" --seed "$run" \
      --record "$tmp/out.mcap" --ground-truth "$tmp/gt.tum" > /dev/null
    end=$(date +%s.%N)
    walls+=("$(echo "$end - $start" | bc -l)")
  done
  median=$(printf '%s\n' "${walls[@]}" | sort -g | sed -n 2p)
  printf '%-20s %10s %8.2f %12.1f\n' "$s" "$duration" "$median" "$(echo "$duration / $median" | bc -l)"
done
