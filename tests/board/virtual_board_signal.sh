#!/usr/bin/env bash
# Starts `nanoservo virtual-board` with the given options, lets it run, sends it SIGNAL and
# checks that it stops within 5 s with exit 0 and that its stderr matches EXPECTED (grep -E).
# Usage: virtual_board_signal.sh NANOSERVO WORK_DIR SIGNAL RUN_SECONDS EXPECTED [options...]
set -u
nanoservo=$1 work=$2 signal=$3 run_s=$4 expected=$5
shift 5
rm -rf "$work"
mkdir -p "$work"
vb_pid=''
cleanup() {
  if [[ -n "$vb_pid" ]] && kill -0 "$vb_pid" 2>/dev/null; then
    kill -KILL "$vb_pid" 2>/dev/null
  fi
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  cat "$work/vb.err" >&2
  exit 1
}
"$nanoservo" virtual-board "$@" >"$work/vb.out" 2>"$work/vb.err" &
vb_pid=$!
for _ in $(seq 100); do
  [[ -s "$work/vb.out" ]] && break
  sleep 0.1
done
grep -qE '^virtual board on /dev/pts/[0-9]+$' "$work/vb.out" || fail "no 'virtual board on' line"
sleep "$run_s"
kill "-$signal" "$vb_pid"
for _ in $(seq 50); do
  kill -0 "$vb_pid" 2>/dev/null || break
  sleep 0.1
done
kill -0 "$vb_pid" 2>/dev/null && fail "still running 5 s after SIG$signal"
wait "$vb_pid"
status=$?
vb_pid=''
(( status == 0 )) || fail "exited $status after SIG$signal, expected 0"
grep -qE "$expected" "$work/vb.err" || fail "stderr does not match '$expected'"
echo "ok: SIG$signal -> exit 0; stderr matches '$expected'"
