#!/usr/bin/env bash
# `nanoservo identify --port` against `nanoservo virtual-board`: the firmware's identify mode on
# the simulated stage, over the pty, then the fit; the fitted a2, a1, a0, b0 against the
# simulated stage's true linear part (identify_truth_check), within TOLERANCE.
# Usage: identify_virtual_board.sh NANOSERVO TRUTH_CHECK WORK TOLERANCE SPEED POINTS AMPLITUDE2
#        STAGE LOAD_G RESONANCE_SCALE DAMPING_SCALE [FLAGGED_AT_LEAST [NAME=LOW:HIGH...]]
# FLAGGED_AT_LEAST: the linearity check must flag at least this many points (hysteresis);
# NAME=LOW:HIGH: a window of a coefficient's relative error instead of TOLERANCE.
set -euo pipefail
nanoservo=$1 check=$2 work=$3 tolerance=$4 speed=$5 points=$6 amplitude2=$7
stage=$8 load=$9 resonance=${10} damping=${11} flagged_at_least=${12:-}
windows=("${@:13}")
rm -rf "$work"
mkdir -p "$work"
source "$(dirname "$0")/virtual_board_session.sh"
start_virtual_board "$nanoservo" "$work" --speed "$speed" --stage "$stage" --load-g "$load" \
  --resonance-scale "$resonance" --damping-scale "$damping"
"$nanoservo" identify --port "$vb_link" --out "$work/out" --points "$points" \
  --amplitude2 "$amplitude2" --no-plots >"$work/identify.out" 2>"$work/identify.err" || {
  cat "$work/identify.err" "$work/identify.out" "$work/vb.err"
  echo "FAIL: nanoservo identify exited $?"
  exit 1
}
stop_virtual_board || true
grep -E "^point" "$work/identify.err" | sed -n '1p;$p'
grep -E "^linearity" "$work/identify.err" || true
cat "$work/identify.out"
"$check" "$work/out/fit.json" "$tolerance" "$stage" "$load" "$resonance" "$damping" "${windows[@]}"
if [[ -n "$flagged_at_least" ]]; then
  flagged=$(sed -n 's/.*linearity: \([0-9]*\) of.*/\1/p' "$work/identify.out")
  if [[ -z "$flagged" || "$flagged" -lt "$flagged_at_least" ]]; then
    echo "FAIL: the linearity check flagged ${flagged:-no} points, expected at least $flagged_at_least"
    exit 1
  fi
  echo "linearity check: $flagged points flagged"
fi
echo PASS
