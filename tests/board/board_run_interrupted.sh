#!/usr/bin/env bash
# Ctrl-C during `board run`: the capture ends, the board is stopped (stop: the reference ramps
# back to rest, then it disarms) before the program leaves, nothing is written, and the exit
# code is 130. The board's status afterwards: idle, and 0 watchdog trips: the stop came from
# the host, not from the watchdog (500 ms) that a killed host would have left it to.
# Usage: board_run_interrupted.sh NANOSERVO SOURCE_DIR WORK_DIR
set -u
nanoservo=$1 source=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
source "$(dirname "${BASH_SOURCE[0]}")/virtual_board_session.sh"
fail() { echo "FAIL: $*" >&2; exit 1; }
"$nanoservo" design "$source/tools/designs/paper-50hz.toml" --out "$work/design" --no-plots \
  --quiet >/dev/null || fail "design"
start_virtual_board "$nanoservo" "$work"
board() { "$nanoservo" board --port "$vb_link" "$@"; }
board load "$work/design" >/dev/null 2>&1 || fail "load"
"$nanoservo" board --port "$vb_link" run --scenario table1-50hz --out "$work/run" \
  --no-plots >"$work/run.out" 2>"$work/run.err" &
run_pid=$!
sleep 1
kill -INT "$run_pid"
wait "$run_pid"
code=$?
(( code == 130 )) || fail "exit $code, not 130: $(cat "$work/run.err")"
grep -q "interrupted at sample [0-9]* of the run: the board stopped (idle); nothing written" \
  "$work/run.err" || fail "message: $(cat "$work/run.err")"
[[ ! -e "$work/run" ]] || fail "an interrupted run wrote $work/run"
board status >"$work/status.out" || fail "status"
grep -q "state      idle" "$work/status.out" || fail "not idle: $(cat "$work/status.out")"
grep -q "watchdog   500 ms, 0 trips" "$work/status.out" || fail "$(cat "$work/status.out")"
echo "ok: interrupted run exit 130, board stopped to idle by the host (0 watchdog trips)," \
  "nothing written"
