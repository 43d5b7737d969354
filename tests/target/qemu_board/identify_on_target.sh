#!/usr/bin/env bash
# `nanoservo identify --port` against the QEMU board image: the identify mode's excitation and
# lock-in on the target's instruction set (hal/boards/mps2/qemu_board), 6 points and one
# amplitude (the image runs at 0.2 to 0.6 times real time), then the fit; the same plan on the
# virtual board (the host build of the same firmware, the same table1-50hz stage) is the
# reference: the two fits agree within 2 % (their 95 % intervals are about 0.35 % each; the
# encoder noise differs between the two boards).
# Usage: identify_on_target.sh NANOSERVO TARGET_QEMU_BOARD QEMU MACHINE IMAGE TRUTH_CHECK WORK
set -euo pipefail
nanoservo=$1 launcher=$2 qemu=$3 machine=$4 image=$5 check=$6 work=$7
rm -rf "$work"
mkdir -p "$work"
serve_pid=''
cleanup() {  # only the launcher this script started, by its id
  if [[ -n "$serve_pid" ]] && kill -0 "$serve_pid" 2>/dev/null; then
    kill -TERM "$serve_pid" 2>/dev/null
    sleep 3
    kill -KILL "$serve_pid" 2>/dev/null
  fi
}
trap cleanup EXIT
plan=(--points 6 --amplitude2 0 --blocks 3 --no-plots)
"$launcher" serve --qemu "$qemu" --machine "$machine" --image "$image" --work "$work/qemu" \
  --link-file "$work/link" >"$work/serve.out" 2>"$work/serve.err" &
serve_pid=$!
for _ in $(seq 100); do
  [[ -s "$work/link" ]] && break
  sleep 0.1
done
[[ -s "$work/link" ]] || { cat "$work/serve.err"; echo "FAIL: no pty"; exit 1; }
"$nanoservo" identify --port "$(cat "$work/link")" --out "$work/target" "${plan[@]}" \
  >"$work/target.out" 2>"$work/target.err" || { cat "$work/target.err"; echo "FAIL: identify"; exit 1; }
cat "$work/target.out"
kill -TERM "$serve_pid"
wait "$serve_pid" || true
serve_pid=''
source "$(dirname "$0")/../../board/virtual_board_session.sh"
start_virtual_board "$nanoservo" "$work" --speed 20
"$nanoservo" identify --port "$vb_link" --out "$work/virtual" "${plan[@]}" \
  >"$work/virtual.out" 2>"$work/virtual.err" || { cat "$work/virtual.err"; echo "FAIL: identify"; exit 1; }
stop_virtual_board || true
"$check" "$work/target/fit.json" 0.02 "$work/virtual/fit.json" 0 1 1
echo PASS
