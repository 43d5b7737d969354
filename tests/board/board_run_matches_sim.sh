#!/usr/bin/env bash
# The headline end to end: `nanoservo virtual-board` (paper stage, fresh), `nanoservo board load`
# of the paper-50hz design, `nanoservo board run --scenario table1-50hz` (a 2 s run, the
# window 1 s + 1 s), against `nanoservo sim --scenario table1-50hz` with the same controller
# (controller.bin of `nanoservo design tools/designs/paper-50hz.toml`), stage and seed.
#
# What must agree, and the tolerance (tools/board/README.md, "board run against sim"):
#  1. The configuration and the origin: the board's r at every record equals sim's r at the
#     same sample n of the run within 2.5 nm. The ramp starts at the measured position: one
#     encoder reading on the first tracking sample, which on the board is another noise draw
#     than sim's (it idled first), so the rests differ by up to a count or two (1.2 nm each),
#     and r by (1 - envelope) times that during the ramp. Lockstep time makes the origin exact at
#     any --speed; speed 4 keeps the test short.
#  2. e_m and L2[e] of e = r - y_measured (the board's error_definition; sim's trace has
#     y_measured, so its indices of the same e are computed here over sim's window):
#     - decimation: the board sees 1 sample in D (D the smallest the 115 200-baud link carries
#       for r, y, u: 89) on a grid whose phase p it does not choose. The indices of sim's own
#       signal on every grid p = 0 .. D-1 give the envelope [min_p, max_p] the board's reading
#       of that signal must fall in (e_m: a max over a subset; L2: a mean over a subset).
#     - noise realization: both run seed 1, but the board's encoder noise at run sample n is
#       draw origin + n of the sequence and sim's is draw n (the board idled `origin` ticks
#       first). The effect of another realization is measured by sim itself, seed 2 against
#       seed 1: s_max = max |Δy_measured| and s_rms = RMS(Δy_measured) over the window.
#       |e_m(a) - e_m(b)| <= max|a - b| and |L2(a) - L2(b)| <= RMS(a - b) (Minkowski), and a
#       second pair of realizations may spread more than the one measured: twice each.
#     So: e_m_board in [min_p e_m - 2 s_max, max_p e_m + 2 s_max], L2_board likewise with s_rms.
#  3. sim's measured_e_m_nm (every sample of r - y_measured) is the envelope's top: the e this
#     script computes from sim's trace is the one sim's metrics.json reports.
# Check 1 fails for an origin one 1 ms batch off (|Δr| up to 15.6 um: arm and the status that
# marks the origin sent in two writes) and for a board that ran before (the stage's hysteresis
# remembers; rest at the measured position starts the ramp elsewhere): hence a fresh board.
# The same check runs on raster-10hz-harmonic (raster-10hz-harmonic.toml): a triangle with rounded
# turn-arounds, whose shape the configure request carries (firmware/link/README.md, offset 72);
# check 1 fails for a board that runs another turnaround_fraction (a sharp triangle differs from
# the rounded one by micrometres at each turn).
# Usage: board_run_matches_sim.sh NANOSERVO SOURCE_DIR WORK_DIR [SCENARIO DESIGN]
#   (default table1-50hz and paper-50hz; both scenarios run 2 s with the window 1 s + 1 s)
set -u
nanoservo=$1 source=$2 work=$3 scenario=${4:-table1-50hz} design=${5:-paper-50hz}
rm -rf "$work"
mkdir -p "$work"
source "$(dirname "${BASH_SOURCE[0]}")/virtual_board_session.sh"
fail() {
  echo "FAIL: $*" >&2
  [[ -e "$work/vb.err" ]] && { echo "--- virtual-board stderr:" >&2; cat "$work/vb.err" >&2; }
  exit 1
}
value() { sed -n "s/^  \"$2\": \([^,]*\),\{0,1\}\$/\1/p" "$1"; }

"$nanoservo" design "$source/tools/designs/$design.toml" --out "$work/design" --no-plots \
  --quiet >/dev/null || fail "design"
"$nanoservo" sim --scenario "$scenario" --controller "$work/design" --out "$work/sim" \
  --no-plots >/dev/null || fail "sim"
sed 's/^seed = 1$/seed = 2/' "$source/sim/scenarios/$scenario.toml" >"$work/seed2.toml"
grep -q '^seed = 2$' "$work/seed2.toml" || fail "no 'seed = 1' in $scenario.toml"
"$nanoservo" sim --scenario "$work/seed2.toml" --controller "$work/design" --out "$work/sim2" \
  --no-plots >/dev/null || fail "sim seed 2"

start_virtual_board "$nanoservo" "$work" --speed 4
port=$vb_link
"$nanoservo" board --port "$port" load "$work/design" >"$work/load.out" 2>"$work/load.err" ||
  fail "load: $(cat "$work/load.err")"
grep -q "^loaded" "$work/load.out" || fail "load: $(cat "$work/load.out")"
"$nanoservo" board --port "$port" run --scenario "$scenario" --out "$work/board" --no-plots \
  >"$work/run.out" 2>"$work/run.err" || fail "run: $(cat "$work/run.err")"
stop_virtual_board

m="$work/board/metrics.json"
D=$(value "$m" decimation)
origin=$(value "$m" origin_sample)
first=$(value "$m" first_sample)
(( $(value "$m" window_records_missing) == 0 )) || fail "records missing in the window"

# 1. r at every record against sim's r at the same n.
r_diff=$(awk -F, 'NR == FNR { if (FNR > 1) r[int($1 * 20000 + 0.5)] = $2; next }
  FNR > 1 { n = int($1 * 20000 + 0.5); if (!(n in r)) { print "missing", n; exit }
            d = $6 - r[n]; if (d < 0) d = -d; if (d > m) m = d }
  END { printf "%.6f\n", m }' "$work/sim/trace.csv" "$work/board/trace.csv")
echo "r: largest difference from sim's $r_diff um (bound 0.0025)"
awk -v d="$r_diff" 'BEGIN { exit !(d <= 0.0025) }' ||
  fail "the board's r differs from sim's by up to $r_diff um: not the same configuration or origin"

# 2. The envelope over the D grid phases, and the realization spread (window: n in [20000, 40000]).
read -r em_lo em_hi l2_lo l2_hi < <(awk -F, -v D="$D" 'NR > 1 {
    n = int($1 * 20000 + 0.5); if (n < 20000 || n > 40000) next
    e = ($2 - $4) * 1000; p = n % D; a = e < 0 ? -e : e
    if (a > em[p]) em[p] = a; ss[p] += e * e; c[p]++ }
  END { lo = 1e9; hi = 0; llo = 1e9; lhi = 0
    for (p = 0; p < D; p++) { l = sqrt(ss[p] / c[p])
      if (em[p] < lo) lo = em[p]; if (em[p] > hi) hi = em[p]
      if (l < llo) llo = l; if (l > lhi) lhi = l }
    printf "%.4f %.4f %.4f %.4f\n", lo, hi, llo, lhi }' "$work/sim/trace.csv")
read -r s_max s_rms < <(paste -d, "$work/sim/trace.csv" "$work/sim2/trace.csv" | awk -F, 'NR > 1 {
    n = int($1 * 20000 + 0.5); if (n < 20000 || n > 40000) next
    d = ($4 - $20) * 1000; s += d * d; c++; if (d < 0) d = -d; if (d > m) m = d }
  END { printf "%.4f %.4f\n", m, sqrt(s / c) }')
em=$(value "$m" e_m_nm)
l2=$(value "$m" l2_nm)
sim_em=$(value "$work/sim/metrics.json" measured_e_m_nm)
sim_l2=$(value "$work/sim/metrics.json" l2_nm)
verdict=$(awk -v em="$em" -v l2="$l2" -v a="$em_lo" -v b="$em_hi" -v c="$l2_lo" -v d="$l2_hi" \
  -v sm="$s_max" -v sr="$s_rms" 'BEGIN {
    ok_e = em >= a - 2 * sm && em <= b + 2 * sm
    ok_l = l2 >= c - 2 * sr && l2 <= d + 2 * sr
    printf "%s e_m %.2f nm in [%.2f, %.2f]; L2 %.2f nm in [%.2f, %.2f]", (ok_e && ok_l) ? "ok" : "FAIL",
      em, a - 2 * sm, b + 2 * sm, l2, c - 2 * sr, d + 2 * sr }')
echo "board: decimation $D, grid phase $(( (first - origin) % D )), origin sample $origin"
echo "sim:   measured_e_m_nm $sim_em, l2_nm $sim_l2 (r - y_true); envelope over the $D grids:" \
  "e_m [$em_lo, $em_hi], L2 of r - y_measured [$l2_lo, $l2_hi]"
echo "noise realization (sim seed 2 vs 1): max |dy| $s_max nm, RMS $s_rms nm"
echo "$verdict"
[[ "$verdict" == ok* ]] || fail "$verdict"
# 3. sim's own figures lie in the same bounds: the envelope's top is sim's measured e_m.
awk -v s="$sim_em" -v b="$em_hi" 'BEGIN { d = s - b; exit !(d < 1e-3 && d > -1e-3) }' ||
  fail "sim's measured_e_m_nm $sim_em is not the envelope's top $em_hi"
echo "ok: board run matches sim"
