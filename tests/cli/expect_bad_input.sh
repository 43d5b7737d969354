#!/usr/bin/env bash
# Runs one `nanoservo` invocation that must be rejected, and checks the contract for bad input:
# exit status 2, one error line on stderr naming the offending item, and no output written.
# Usage: expect_bad_input.sh NANOSERVO EXPECTED_SUBSTRING OUT_DIR -- ARGS...
# OUT_DIR's parent is the test's own and is removed first: it must not exist afterwards.
# EXPECT_STATUS in the environment replaces the expected status 2.
set -u
nanoservo=$1 expected=$2 out_dir=$3
shift 4
rm -rf "$out_dir"
# A failed run must not leave the directories above OUT_DIR either (they were created for the
# staging directory and left behind); each test has a parent of its own, so the staging check
# below does not see another test's staging directory running in parallel.
parent=$(dirname "$out_dir")
rm -rf "$parent"
stderr_file=$(mktemp)
"$nanoservo" "$@" >/dev/null 2>"$stderr_file"
status=$?
message=$(cat "$stderr_file")
rm -f "$stderr_file"
fail() { echo "FAIL: nanoservo $*" >&2; echo "stderr was: $message" >&2; exit 1; }
expected_status=${EXPECT_STATUS:-2}
[[ $status -eq $expected_status ]] || fail "$@ exited $status, expected $expected_status"
grep -qF -- "$expected" <<<"$message" || fail "$@: error does not name '$expected'"
lines=$(grep -c . <<<"$message")
[[ $lines -le 3 ]] || fail "$@: $lines lines of error output, expected one clear message"
if [[ -e "$out_dir" ]]; then fail "$@: wrote $out_dir despite the error"; fi
staging=$(find "$parent" -maxdepth 1 -name '.nanoservo-staging-*' 2>/dev/null | head -1)
[[ -z "$staging" ]] || fail "$@: left a staging directory $staging"
if [[ -e "$parent" ]]; then fail "$@: left the directory $parent it created for the output"; fi
echo "ok: exit $status, '$message'"
