#!/usr/bin/env bash
# The flow `nanoservo board` runs against the virtual board (tests/board/board_run_matches_sim.sh),
# against the QEMU board image, with the command handler on the target's instruction set:
# `target_qemu_board serve` (UART0 on a pty), `board info` (the core's numeric format), `board
# load` of the paper-50hz design, `board run` of table1-50hz shortened to 0.6 s (window 0.35 s +
# 0.25 s, 12.5 periods, to keep the test short: the image runs at 0.2 to 0.6 times real time, by
# the machine's load), then `board status`: idle, no overrun, no fault.
# Checks: the run wrote metrics.json with no record missing in the window, and its e_m and L2[e]
# of e = r - y_measured are within the project's acceptance bounds of the scenario ([targets]:
# 450 nm, 160 nm; the window starts 0.1 s after the ramp, 5 time constants of the slowest
# closed-loop mode, -51 rad/s: under 1 % of the start-up transient is left).
# Usage: board_cli_run.sh NANOSERVO TARGET_QEMU_BOARD QEMU MACHINE IMAGE SOURCE_DIR WORK_DIR
set -u
nanoservo=$1 launcher=$2 qemu=$3 machine=$4 image=$5 source=$6 work=$7
rm -rf "$work"
mkdir -p "$work"
serve_pid=''
# Only the launcher this script started, by its id (it stops its QEMU on SIGTERM).
cleanup() {
  if [[ -n "$serve_pid" ]] && kill -0 "$serve_pid" 2>/dev/null; then
    kill -TERM "$serve_pid" 2>/dev/null
    sleep 3
    kill -KILL "$serve_pid" 2>/dev/null
  fi
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  [[ -e "$work/serve.err" ]] && { echo "--- target_qemu_board serve:" >&2; cat "$work/serve.err" >&2; }
  exit 1
}
value() { sed -n "s/^  \"$2\": \([^,]*\),\{0,1\}\$/\1/p" "$1"; }

"$nanoservo" design "$source/tools/designs/paper-50hz.toml" --out "$work/design" --no-plots \
  --quiet >/dev/null || fail "design"
sed -e 's/^duration_s = 2.0$/duration_s = 0.6/' -e 's/^t0_s = 1.0$/t0_s = 0.35/' \
  -e 's/^tf_s = 1.0$/tf_s = 0.25/' "$source/sim/scenarios/table1-50hz.toml" >"$work/short.toml"
[[ $(grep -c '^duration_s = 0.6$\|^t0_s = 0.35$\|^tf_s = 0.25$' "$work/short.toml") == 3 ]] ||
  fail "table1-50hz.toml no longer has duration_s = 2.0, t0_s = 1.0, tf_s = 1.0"

"$launcher" serve --qemu "$qemu" --machine "$machine" --image "$image" --work "$work/qemu" \
  --link-file "$work/link" >"$work/serve.out" 2>"$work/serve.err" &
serve_pid=$!
for _ in $(seq 100); do
  [[ -s "$work/link" ]] && break
  sleep 0.1
done
[[ -s "$work/link" ]] || fail "no --link-file within 10 s"
port=$(cat "$work/link")
numeric=f32
[[ "$machine" == mps2-an385 ]] && numeric=q31

board() { "$nanoservo" board --port "$port" "$@"; }
board info >"$work/info.out" 2>"$work/info.err" || fail "info: $(cat "$work/info.err")"
cat "$work/info.out"
grep -q "nanoservo qemu $machine" "$work/info.out" || fail "info names another firmware"
grep -q "20000 Hz, $numeric" "$work/info.out" || fail "info: not 20 kHz $numeric"
board load "$work/design" >"$work/load.out" 2>"$work/load.err" || fail "load: $(cat "$work/load.err")"
grep -q "^loaded" "$work/load.out" || fail "load: $(cat "$work/load.out")"
board run --scenario "$work/short.toml" --controller "$work/design" --out "$work/board" \
  --no-plots >"$work/run.out" 2>"$work/run.err" || fail "run: $(cat "$work/run.err")"
board status >"$work/status.out" 2>&1 || fail "status: $(cat "$work/status.out")"
cat "$work/status.out"
grep -q "^state *idle, latched fault none" "$work/status.out" || fail "not idle without a fault"
grep -q "^overruns *0;" "$work/status.out" || fail "the supervisor counted an overrun"

m="$work/board/metrics.json"
[[ -s "$m" ]] || fail "no metrics.json"
(( $(value "$m" window_records_missing) == 0 )) || fail "records missing in the window"
em=$(value "$m" e_m_nm)
l2=$(value "$m" l2_nm)
echo "board run on $machine: decimation $(value "$m" decimation), e_m $em nm, L2 $l2 nm"
awk -v em="$em" -v l2="$l2" 'BEGIN { exit !(em > 0 && em <= 450 && l2 > 0 && l2 <= 160) }' ||
  fail "e_m $em nm or L2 $l2 nm outside the acceptance bounds 450 / 160 nm"
echo "ok: the board flow against the QEMU board image"
