#!/usr/bin/env bash
# usage: run_cairnd_check.sh CAIRN CAIRND MANIFEST_TOOL PROFILE WORK_DIR
# cairn simulate -> cairnd --lockstep --record -> manifest from the input -> @mcap/core check of
# cairnd's recording.
set -euo pipefail
cairn="$1"; cairnd="$2"; manifest_tool="$3"; profile="$4"; work_dir="$5"
js_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [[ ! -d "$js_dir/node_modules/@mcap/core" ]]; then
  echo "mcap_js: $js_dir/node_modules is missing; run tools/setup-deps --tests (it runs npm ci there)" >&2
  exit 1
fi
rm -rf "$work_dir"; mkdir -p "$work_dir"
"$cairn" simulate vlp16-room --profile "$profile" -o "$work_dir/input.mcap" --duration-s 2
"$cairnd" --config "$profile" --replay "$work_dir/input.mcap" --lockstep --record recorded.mcap \
  --no-map --output-dir "$work_dir" --log-level warn > "$work_dir/cairnd.out"
"$manifest_tool" "$work_dir/input.mcap" "$work_dir/recorded.mcap" "$work_dir/expected.json"
node "$js_dir/check_mcap.mjs" "$work_dir/recorded.mcap" "$work_dir/expected.json"
