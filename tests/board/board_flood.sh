#!/usr/bin/env bash
# The virtual board flooded with commands and malformed frames at the pty's full rate for 60 s
# of simulated time (link_flood.cpp says what it sends and checks): it keeps answering every
# valid command and keeps its state. --speed 6 keeps the wall time near 10 s; simulated time
# is lockstep, so the board sees 60 s of its own time whatever the host's speed.
# Usage: board_flood.sh NANOSERVO LINK_FLOOD WORK_DIR
set -u
nanoservo=$1 flood=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
vb_pid=''
cleanup() {
  if [[ -n "$vb_pid" ]] && kill -0 "$vb_pid" 2>/dev/null; then
    kill -TERM "$vb_pid" 2>/dev/null
    sleep 1
    kill -KILL "$vb_pid" 2>/dev/null
  fi
}
trap cleanup EXIT
"$nanoservo" virtual-board --speed 6 --link-file "$work/link" >/dev/null 2>"$work/vb.err" &
vb_pid=$!
for _ in $(seq 100); do
  [[ -s "$work/link" ]] && break
  sleep 0.1
done
[[ -s "$work/link" ]] || { echo "FAIL: no --link-file" >&2; exit 1; }
"$flood" "$(cat "$work/link")" 60
status=$?
kill -TERM "$vb_pid"
wait "$vb_pid"
vb_pid=''
cat "$work/vb.err"
exit $status
