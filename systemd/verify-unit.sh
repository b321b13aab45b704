#!/bin/bash
# Checks systemd/cairnd.service with `systemd-analyze verify`. Usage: verify-unit.sh CAIRND_BINARY
# verify insists that ExecStart's binary exists, so the unit is copied to a temporary folder with
# /usr/bin/cairnd replaced by CAIRND_BINARY (e.g. the freshly built one). Any diagnostic that names the
# unit counts as a failure, warnings included. Exits 0 with "skipped" when systemd-analyze is missing.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
unit="$here/cairnd.service"

if [[ $# -ne 1 ]]; then
  echo "usage: $0 CAIRND_BINARY" >&2
  exit 2
fi
binary=$(realpath -- "$1" 2>/dev/null || true)
if [[ -z "$binary" || ! -x "$binary" ]]; then
  echo "verify-unit: '$1' is not an executable file" >&2
  exit 2
fi
if ! command -v systemd-analyze >/dev/null 2>&1; then
  echo "verify-unit: skipped (systemd-analyze not installed)"
  exit 0
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
grep -q '^ExecStart=/usr/bin/cairnd ' "$unit" || { echo "verify-unit: ExecStart=/usr/bin/cairnd not found in $unit" >&2; exit 1; }
sed "s|^ExecStart=/usr/bin/cairnd |ExecStart=$binary |" "$unit" > "$work/cairnd.service"

status=0
output=$(SYSTEMD_LOG_COLOR=0 systemd-analyze verify --man=no "$work/cairnd.service" 2>&1) || status=$?
# Diagnostics about other units on the host (e.g. a broken unrelated unit) are not ours.
ours=$(grep -F "cairnd.service" <<<"$output" || true)
if [[ $status -ne 0 || -n "$ours" ]]; then
  echo "verify-unit: systemd-analyze verify failed (exit $status):" >&2
  echo "$output" >&2
  exit 1
fi
echo "verify-unit: cairnd.service OK ($(systemd-analyze --version | head -n1))"
