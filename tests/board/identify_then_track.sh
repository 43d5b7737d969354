#!/usr/bin/env bash
# identify -> design -> load -> track over the link to the virtual board: the 150 g stage (the
# shipped paper-50hz design is certified to 110 g) identified by `nanoservo identify --port`
# (firmware identify mode, default excitation), identified.toml designed, the design loaded and
# `board run --scenario table1-50hz`; the same run with the shipped design beside it. Passes if
# the identified design meets table1-50hz's targets (e_m <= 450 nm, L2[e] <= 160 nm).
# Usage: identify_then_track.sh NANOSERVO DESIGNS_DIR WORK SPEED
set -euo pipefail
nanoservo=$1 designs=$2 work=$3 speed=$4
rm -rf "$work"
mkdir -p "$work"
source "$(dirname "$0")/virtual_board_session.sh"
start_virtual_board "$nanoservo" "$work" --speed "$speed" --scenario table1-50hz --load-g 150
"$nanoservo" identify --port "$vb_link" --out "$work/identified" --no-plots \
  >"$work/identify.out" 2>"$work/identify.err" || {
  cat "$work/identify.err" "$work/identify.out"
  echo "FAIL: identify"
  exit 1
}
cat "$work/identify.out"
"$nanoservo" design "$work/identified/identified.toml" --out "$work/design-identified" --no-plots -q
"$nanoservo" design "$designs/paper-50hz.toml" --out "$work/design-shipped" --no-plots -q
run() {  # NAME: board run with that design, its metrics line
  "$nanoservo" board --port "$vb_link" run --scenario table1-50hz \
    --controller "$work/design-$1" --out "$work/run-$1" --no-plots >"$work/run-$1.out" \
    2>"$work/run-$1.err" || {
    cat "$work/run-$1.err"
    echo "FAIL: board run with the $1 design"
    exit 1
  }
}
run identified
run shipped
stop_virtual_board || true
metric() { sed -n "s/.*\"$2\": *\([-0-9.e+]*\).*/\1/p" "$work/run-$1/metrics.json" | head -1; }
printf '150 g stage, table1-50hz on the virtual board (targets e_m <= 450 nm, L2[e] <= 160 nm):\n'
for d in identified shipped; do
  printf '  %-10s design: e_m %8.1f nm  L2[e] %7.1f nm  sat[u]_m %.4f V\n' "$d" \
    "$(metric "$d" e_m_nm)" "$(metric "$d" l2_nm)" "$(metric "$d" sat_u_m_v)"
done
awk -v e="$(metric identified e_m_nm)" -v l="$(metric identified l2_nm)" \
  'BEGIN { if (e <= 450.0 && l <= 160.0) { print "PASS"; exit 0 } print "FAIL: targets missed"; exit 1 }'
