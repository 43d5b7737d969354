#!/usr/bin/env bash
# `board track` then `board monitor`: the monitor's keepalive (a status every 100 ms while the
# board is armed) holds off the link watchdog (500 ms by default) for a 1.5 s capture, the
# board tracks throughout, and `board stop` brings it back to idle. Without a host the watchdog
# disarms it: a second `track` followed by 1 s of silence leaves it idle with one trip.
# Usage: board_track_monitor.sh NANOSERVO SOURCE_DIR WORK_DIR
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
board track --frequency 50 --amplitude 40 --offset 50 >"$work/track.out" || fail "track"
board monitor --seconds 1.5 --out "$work/monitor" --no-plots >/dev/null 2>&1 || fail "monitor"
# trace.csv: t,sample,state,...: every record after the first 0.1 s is tracking (2).
not_tracking=$(awk -F, 'NR > 1 && $1 > 0.1 && $3 != 2' "$work/monitor/trace.csv" | wc -l)
(( not_tracking == 0 )) || fail "$not_tracking records not tracking during the monitor"
board status >"$work/status1.out" || fail "status"
grep -q "state      tracking" "$work/status1.out" || fail "$(cat "$work/status1.out")"
grep -q "watchdog   500 ms, 0 trips" "$work/status1.out" || fail "$(cat "$work/status1.out")"
board stop >"$work/stop.out" || fail "stop"
grep -q "stop: idle" "$work/stop.out" || fail "$(cat "$work/stop.out")"
board track --frequency 50 --amplitude 40 --offset 50 >/dev/null || fail "track again"
sleep 1
board status >"$work/status2.out" || fail "status"
grep -q "state      idle" "$work/status2.out" || fail "not idle: $(cat "$work/status2.out")"
grep -q "watchdog   500 ms, 1 trips" "$work/status2.out" || fail "$(cat "$work/status2.out")"
echo "ok: tracked through a 1.5 s monitor with 0 watchdog trips; stop -> idle; silent host ->" \
  "watchdog trip, idle"
