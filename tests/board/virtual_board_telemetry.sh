#!/usr/bin/env bash
# End to end through the program: `nanoservo virtual-board` in the background, `nanoservo board
# monitor` on its pty. Checks that the board boots idle and stays so (every record: state idle,
# no fault, the safe DAC code 0), that records arrive at the loop rate over the decimation
# times the speed, that every missing record is one the device itself counted as dropped (a pty
# corrupts nothing), and that SIGTERM stops the board with exit 0 while a client that was
# listening gets the lost-device error, exit 3, with nothing written.
# Usage: virtual_board_telemetry.sh NANOSERVO WORK_DIR SPEED SECONDS [virtual-board options...]
set -u
nanoservo=$1 work=$2 speed=$3 seconds=$4
shift 4
rm -rf "$work"
mkdir -p "$work"
vb_pid='' listener_pid=''
# Only the processes this script started, by their ids: a failed check leaves nothing running.
cleanup() {
  for pid in $listener_pid $vb_pid; do
    if kill -0 "$pid" 2>/dev/null; then
      kill -TERM "$pid" 2>/dev/null
      sleep 1
      kill -KILL "$pid" 2>/dev/null
    fi
  done
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  echo "--- virtual-board stderr:" >&2
  cat "$work/vb.err" >&2
  exit 1
}
# A key of metrics.json as nlohmann's dump(2) writes it: '  "key": value,'.
value() { sed -n "s/^  \"$1\": \([^,]*\),\{0,1\}\$/\1/p" "$work/monitor/metrics.json"; }

"$nanoservo" virtual-board --speed "$speed" --link-file "$work/link" "$@" \
  >"$work/vb.out" 2>"$work/vb.err" &
vb_pid=$!
for _ in $(seq 100); do
  [[ -s "$work/link" ]] && break
  sleep 0.1
done
[[ -s "$work/link" ]] || fail "no --link-file within 10 s"
port=$(cat "$work/link")
[[ "$(head -1 "$work/vb.out")" == "virtual board on $port" ]] ||
  fail "first line '$(head -1 "$work/vb.out")', expected 'virtual board on $port'"

"$nanoservo" board --port "$port" monitor --seconds "$seconds" --out "$work/monitor" \
  >"$work/monitor.out" 2>"$work/monitor.err" || fail "monitor: $(cat "$work/monitor.err")"

# Records: 20 kHz / decimation 20 = 1 kHz of simulated time, times the speed. The pacer
# releases each 1 ms batch (one record) at its due instant (absolute sleeps), so the count over
# the monitor's window is exact to a batch at either end (the 2), plus the records that arrive
# between the port's open and the capture's first read (well under 1 ms); a board or monitor
# descheduled at the window's end shifts records out of it, allowed for up to 100 ms of wall
# time on a shared machine (the 0.1 s).
received=$(value records_received)
expected=$(awk -v s="$seconds" -v v="$speed" 'BEGIN { printf "%d", s * 1000 * v }')
slack=$(awk -v v="$speed" 'BEGIN { printf "%d", 2 + 0.1 * 1000 * v }')
(( received >= expected - slack && received <= expected + slack )) ||
  fail "$received records in $seconds s at speed $speed, expected $expected ± $slack"
[[ $(value decimation) == 20 ]] || fail "decimation $(value decimation), expected 20"
[[ $(value records_missing) == $(value device_overflow) ]] ||
  fail "$(value records_missing) records missing, the device dropped $(value device_overflow)"
grep -q '"bad_crc": 0' "$work/monitor/metrics.json" || fail "frames rejected on a pty"
# trace.csv: t,sample,state,fault,dac_code,...: idle (0), no fault, the safe code 0 throughout.
not_idle=$(awk -F, 'NR > 1 && ($3 != 0 || $4 != 0 || $5 != 0)' "$work/monitor/trace.csv" | wc -l)
(( not_idle == 0 )) || fail "$not_idle records not idle at the safe code"
rows=$(($(wc -l <"$work/monitor/trace.csv") - 1))
(( rows == received )) || fail "trace.csv has $rows rows for $received records"

"$nanoservo" board --port "$port" monitor --seconds 60 --out "$work/listener" \
  >/dev/null 2>"$work/listener.err" &
listener_pid=$!
sleep 1
kill -TERM "$vb_pid"
for _ in $(seq 50); do
  kill -0 "$vb_pid" 2>/dev/null || break
  sleep 0.1
done
kill -0 "$vb_pid" 2>/dev/null && fail "still running 5 s after SIGTERM"
wait "$vb_pid"
status=$?
vb_pid=''
(( status == 0 )) || fail "virtual-board exited $status after SIGTERM, expected 0"
grep -q "virtual board: stopped" "$work/vb.err" || fail "no closing summary"
[[ ! -e "$work/link" ]] || fail "the link file outlived the board"
wait "$listener_pid"
status=$?
listener_pid=''
(( status == 3 )) || fail "the listener exited $status when the board went, expected 3"
grep -q "lost the port $port" "$work/listener.err" || fail "listener: $(cat "$work/listener.err")"
[[ ! -e "$work/listener" ]] || fail "the listener wrote $work/listener for an incomplete capture"
echo "ok: $received records in $seconds s at speed $speed (expected $expected ± $slack), idle," \
  "SIGTERM -> exit 0, listener -> exit 3"
