# Sourced by the board tests that drive `nanoservo virtual-board`: starts one in the background,
# waits for the pty path it writes to --link-file, and stops it (SIGTERM, then SIGKILL after 1 s)
# when the script exits, whatever path the script leaves by.
# Usage: start_virtual_board NANOSERVO WORK_DIR [virtual-board options...]; then $vb_link is the
# pty path, and stop_virtual_board ends it and waits (its exit status is the board's).
vb_pid=''
vb_link=''
stop_virtual_board_on_exit() {
  if [[ -n "$vb_pid" ]] && kill -0 "$vb_pid" 2>/dev/null; then
    kill -TERM "$vb_pid" 2>/dev/null
    sleep 1
    kill -KILL "$vb_pid" 2>/dev/null
  fi
}
trap stop_virtual_board_on_exit EXIT
start_virtual_board() {
  local nanoservo=$1 work=$2
  shift 2
  "$nanoservo" virtual-board "$@" --link-file "$work/link" >"$work/vb.out" 2>"$work/vb.err" &
  vb_pid=$!
  for _ in $(seq 100); do
    [[ -s "$work/link" ]] && break
    sleep 0.1
  done
  [[ -s "$work/link" ]] || { echo "FAIL: no --link-file within 10 s" >&2; exit 1; }
  vb_link=$(cat "$work/link")
}
stop_virtual_board() {
  kill -TERM "$vb_pid"
  wait "$vb_pid"
  local status=$?
  vb_pid=''
  return $status
}
