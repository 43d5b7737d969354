#!/usr/bin/env bash
# An existing --out directory that the user cannot write in: refused before the job runs (exit 2,
# one message naming it, nothing on stdout), not after it ran and printed its results.
# Usage: expect_out_not_writable.sh NANOSERVO WORK -- ARGS... (ARGS get --out WORK/out appended)
# Root writes anywhere, so as root the program runs as nobody; without setpriv the test skips (77).
set -u
nanoservo=$1 work=$2
shift 3
rm -rf "$work"
mkdir -p "$work/out"
chmod 777 "$work"
chmod 555 "$work/out"
run=("$nanoservo")
if [[ $(id -u) -eq 0 ]]; then
  command -v setpriv >/dev/null || exit 77
  run=(setpriv --reuid=65534 --regid=65534 --clear-groups "$nanoservo")
fi
stdout=$("${run[@]}" "$@" --out "$work/out" 2>"$work.stderr")
status=$?
message=$(cat "$work.stderr")
rm -f "$work.stderr"
fail() { echo "FAIL: $*; stderr: $message" >&2; exit 1; }
[[ $status -eq 2 ]] || fail "exit status $status, expected 2"
grep -qF -- "cannot write in $work/out" <<<"$message" || fail "the message does not name $work/out"
[[ -z "$stdout" ]] || fail "printed results before refusing: $stdout"
[[ -z "$(ls -A "$work/out")" ]] || fail "wrote into $work/out"
[[ -z "$(find "$work" -maxdepth 1 -name '.nanoservo-staging-*')" ]] || fail "left a staging directory"
chmod 755 "$work/out"
echo "ok: '$message'"
