#!/usr/bin/env bash
# `nanoservo board` against a device that is not what it should be: one clear message, exit 2
# for bad input (another protocol version, a blob for another loop rate), exit 3 for a device
# that does not answer or goes away mid-run, and nothing written (tools/board/README.md,
# "Errors").
# Usage: board_bad_device.sh NANOSERVO FAKE_DEVICE SOURCE_DIR WORK_DIR CASE
#   CASE: version | silent | rate | budget | lost_mid_run
set -u
nanoservo=$1 fake=$2 source=$3 work=$4 case=$5
rm -rf "$work"
mkdir -p "$work"
device_pid=''
cleanup() {
  if [[ -n "$device_pid" ]] && kill -0 "$device_pid" 2>/dev/null; then
    kill -TERM "$device_pid" 2>/dev/null
    sleep 1
    kill -KILL "$device_pid" 2>/dev/null
  fi
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# Waits for the device's first line "virtual board on PATH"; sets $port.
wait_for_port() {
  for _ in $(seq 100); do
    port=$(sed -n 's/^virtual board on //p' "$work/device.out")
    [[ -n "$port" ]] && return
    sleep 0.1
  done
  fail "no port announced within 10 s"
}
# Runs nanoservo; checks the exit status, one message naming $2, and that $work/out is absent.
expect() {
  local status=$1 text=$2
  shift 2
  "$nanoservo" "$@" >"$work/stdout" 2>"$work/stderr"
  local got=$?
  (( got == status )) || fail "nanoservo $* exited $got, expected $status: $(cat "$work/stderr")"
  grep -qF -- "$text" "$work/stderr" || fail "nanoservo $*: '$(cat "$work/stderr")' lacks '$text'"
  (( $(grep -c . "$work/stderr") <= 3 )) || fail "more than one message: $(cat "$work/stderr")"
  [[ ! -e "$work/out" ]] || fail "nanoservo $* wrote $work/out"
  echo "ok: exit $got, $(tail -1 "$work/stderr")"
}

case $case in
  version | silent)
    mode=silent
    [[ $case == version ]] && mode=v2
    "$fake" "$mode" 60 >"$work/device.out" &
    device_pid=$!
    wait_for_port
    if [[ $case == version ]]; then
      expect 2 "firmware speaks protocol version 2, this host speaks 1" board --port "$port" info
      expect 2 "firmware speaks protocol version 2, this host speaks 1" \
        board --port "$port" run --scenario table1-50hz --out "$work/out"
    else
      expect 3 "no response to \`hello\` within 2000 ms" board --port "$port" status
    fi
    ;;
  rate | budget | lost_mid_run)
    "$nanoservo" virtual-board --speed 1 >"$work/device.out" 2>"$work/device.err" &
    device_pid=$!
    wait_for_port
    if [[ $case == budget ]]; then
      # r, y, u at decimation 20 need 46 000 bytes/s; 115 200 baud carries 10 340 after the
      # keepalive (link_budget.hpp): refused before anything is configured.
      expect 2 "all of them need decimation 89" board --port "$port" run --scenario table1-50hz \
        --decimation 20 --out "$work/out"
      grep -qF "at decimation 20 no channel fits" "$work/stderr" || fail "$(cat "$work/stderr")"
      "$nanoservo" board --port "$port" status >"$work/status.out" || fail "status"
      grep -q "link       3 frames ok" "$work/status.out" ||
        fail "more than hello reached the board: $(cat "$work/status.out")"
    elif [[ $case == rate ]]; then
      # paper-50hz designed at 10 kHz instead of 20 kHz: refused on the host, nothing uploaded.
      sed 's/^rate_hz = 20000.0$/rate_hz = 10000.0/' "$source/tools/designs/paper-50hz.toml" \
        >"$work/paper-10khz.toml"
      "$nanoservo" design "$work/paper-10khz.toml" --out "$work/design-10khz" --no-plots \
        --quiet >/dev/null || fail "design at 10 kHz"
      expect 2 "controller designed for 10000 Hz, the board's loop runs at 20000 Hz" \
        board --port "$port" load "$work/design-10khz"
      "$nanoservo" board --port "$port" status >"$work/status.out" || fail "status"
      grep -q "upload     none, 0 bytes received, 0 abandoned" "$work/status.out" ||
        fail "an upload reached the board: $(cat "$work/status.out")"
    else
      "$nanoservo" design "$source/tools/designs/paper-50hz.toml" --out "$work/design" \
        --no-plots --quiet >/dev/null || fail "design"
      "$nanoservo" board --port "$port" load "$work/design" >/dev/null 2>&1 || fail "load"
      "$nanoservo" board --port "$port" run --scenario table1-50hz --out "$work/out" \
        >"$work/stdout" 2>"$work/stderr" &
      run_pid=$!
      sleep 1
      kill -TERM "$device_pid"
      wait "$device_pid"
      device_pid=''
      wait "$run_pid"
      got=$?
      (( got == 3 )) || fail "run exited $got when the board went away, expected 3"
      grep -q "lost the port $port.*nothing written" "$work/stderr" ||
        fail "run: $(cat "$work/stderr")"
      [[ ! -e "$work/out" ]] || fail "run wrote $work/out for an incomplete run"
      ls -a "$work" | grep -q staging && fail "a staging directory was left"
      echo "ok: exit 3, $(tail -1 "$work/stderr")"
    fi
    ;;
  *) fail "unknown case $case" ;;
esac
