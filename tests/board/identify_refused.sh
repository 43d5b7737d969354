#!/usr/bin/env bash
# Bad input to `nanoservo identify --port`: an excitation that would saturate the drive (bias
# 9.9 V + 0.2 V over a 10 V DAC) or leave the travel (bias 8 V: 117 um + the peak swing beyond
# 120 um) is refused by the board before anything moves: one message naming the limit, exit 2,
# no output directory, the board idle at the safe code with no sample moved (status).
# Usage: identify_refused.sh NANOSERVO WORK
set -euo pipefail
nanoservo=$1 work=$2
rm -rf "$work"
mkdir -p "$work"
source "$(dirname "$0")/virtual_board_session.sh"
start_virtual_board "$nanoservo" "$work" --speed 4 --stage linear
expect_refused() {  # NAME PATTERN OPTIONS...
  local name=$1 pattern=$2
  shift 2
  set +e
  "$nanoservo" identify --port "$vb_link" --out "$work/$name" --no-plots "$@" \
    >"$work/$name.out" 2>"$work/$name.err"
  local status=$?
  set -e
  cat "$work/$name.err"
  [[ $status -eq 2 ]] || { echo "FAIL: $name exited $status, expected 2"; exit 1; }
  grep -qE "$pattern" "$work/$name.err" || { echo "FAIL: $name: no '$pattern'"; exit 1; }
  [[ ! -e "$work/$name" ]] || { echo "FAIL: $name wrote $work/$name"; exit 1; }
}
expect_refused drive "identify-start: refused: excitation would drive the output to 10.1 V, beyond 10 V" \
  --bias 9.9
expect_refused travel "identify-start: refused: excitation would move the stage to [0-9.]+ um, beyond the travel limit 120 um" \
  --bias 8
"$nanoservo" board --port "$vb_link" status >"$work/status.out"
grep -q "state      idle" "$work/status.out" || { cat "$work/status.out"; echo "FAIL: not idle"; exit 1; }
grep -q "latched fault none" "$work/status.out" || { cat "$work/status.out"; exit 1; }
stop_virtual_board || true
echo PASS
