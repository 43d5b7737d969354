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
source "$(dirname "${BASH_SOURCE[0]}")/virtual_board_session.sh"
start_virtual_board "$nanoservo" "$work" --speed 6
"$flood" "$vb_link" 60
status=$?
stop_virtual_board
cat "$work/vb.err"
exit $status
