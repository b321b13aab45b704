#!/usr/bin/env bash
# usage: run_cross_check.sh FIXTURE_WRITER COMPRESSION WORK_DIR
# Writes a recording + manifest with cairn's writer, then verifies it with @mcap/core in Node.
set -euo pipefail
writer="$1"
compression="$2"
work_dir="$3"
js_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"

if ! command -v node >/dev/null 2>&1; then
  echo "mcap_js: node is not installed; run tools/setup-deps --tests" >&2
  exit 1
fi
if [[ ! -d "$js_dir/node_modules/@mcap/core" ]]; then
  echo "mcap_js: $js_dir/node_modules is missing; run tools/setup-deps --tests (it runs npm ci there)" >&2
  exit 1
fi

mkdir -p "$work_dir"
"$writer" "$compression" "$work_dir/fixture.mcap" "$work_dir/expected.json"
node "$js_dir/check_mcap.mjs" "$work_dir/fixture.mcap" "$work_dir/expected.json"
