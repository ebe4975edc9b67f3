#!/usr/bin/env bash
# CLI contract: exit codes, messages naming the field, and what `check` / `qp` print.
# usage: run_cli_tests.sh EMPCC_BINARY SOURCE_DIR
set -u
empcc=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
pass=0; fail=0

# expect CODE PATTERN -- command...: exit code and a regex on stdout+stderr.
expect() {
  local code=$1 pattern=$2; shift 3
  local out rc
  out=$("$@" 2>&1); rc=$?
  if [ "$rc" -eq "$code" ] && grep -qE -- "$pattern" <<<"$out"; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1)); echo "FAIL: $* -> exit $rc (want $code), pattern '$pattern'"; echo "$out" | head -5
  fi
}

# Bad files: copies of the paper crane with one field broken (sed on its one-line fields).
crane=$src/examples/paper_crane.json
sed 's/"c": 50/"c": 120/' "$crane" > "$tmp/bad_c.json"
sed 's/"mC": 38/"mC": -38/' "$crane" > "$tmp/bad_mass.json"
sed 's/"Cc": 20/"Cc": 20, "Cx": 1/' "$crane" > "$tmp/unknown.json"
sed 's/"dx_max": 0.5/"dx_max": "half"/' "$crane" > "$tmp/type.json"
printf '{ "crane": ' > "$tmp/truncated.json"

expect 0 "pendulum +natural period" -- "$empcc" check "$crane"
expect 0 "c = 50, no move blocking, tail zero" -- "$empcc" check "$crane"
expect 0 "c = 50, the moves in 5 blocks, tail zero" -- "$empcc" check "$src/examples/paper_crane_blocked.json"
expect 0 "mpQP +50 variables, 300 constraint rows, 4 parameters" -- "$empcc" check "$crane"
expect 0 "mpQP +2 variables, 4 constraint rows, 2 parameters" -- "$empcc" check "$src/examples/double_integrator_mpqp.json"
expect 0 "crane +mC = 45 kg" -- "$empcc" check "$src/examples/paper_crane_errors.json"
expect 2 "mpc.c = 120" -- "$empcc" check "$tmp/bad_c.json"
expect 2 "crane.mC = -38: must be > 0" -- "$empcc" check "$tmp/bad_mass.json"
expect 2 "crane.Cx: unknown field" -- "$empcc" check "$tmp/unknown.json"
expect 2 "dx_max = \"half\": number expected" -- "$empcc" qp "$tmp/type.json" --theta 0,0,0,0
expect 2 "truncated.json: invalid JSON" -- "$empcc" check "$tmp/truncated.json"
expect 2 "nonexistent.json: cannot open file" -- "$empcc" check "$tmp/nonexistent.json"
expect 1 "--theta.*expected 4" -- "$empcc" qp "$crane" --theta 1,2
expect 1 "--theta: 'abc' is not a finite number" -- "$empcc" qp "$crane" --theta 0,abc,0,0
expect 1 "--theta: 'nan' is not a finite number" -- "$empcc" qp "$crane" --theta 0,nan,0,0
expect 1 "" -- "$empcc" frobnicate
expect 0 "^u0 +150$" -- "$empcc" qp "$crane" --theta 0.3,0.05,-0.1,0.985
expect 0 "KKT residual" -- "$empcc" qp "$crane" --theta 0.3,0.05,-0.1,0.985
expect 0 "^u0 +-1$" -- "$empcc" qp "$src/examples/double_integrator_mpqp.json" --theta 1,2
# c = 5 with a zero tail cannot keep the cart velocity in limits from this state: exit 3.
sed 's/"c": 50/"c": 5/' "$crane" > "$tmp/c5.json"
expect 3 "^empcc: infeasible: the QP is infeasible at theta = .*no input sequence keeps" -- "$empcc" qp "$tmp/c5.json" --theta 1.1263386658981156,0.11976186959993179,0.98217960539375415,-0.032043919168433188

# alpha (paper section IV): both methods, and the reachable range on a bad dx_max.
expect 0 "^alpha +0.985095325 m/s" -- "$empcc" alpha "$crane"
expect 0 "agreement +\|Ipopt - bracketing\|" -- "$empcc" alpha "$crane"
expect 1 "\(0, 0.638471991\] m" -- "$empcc" alpha "$crane" --dx-max 0
expect 2 "alpha needs a crane file" -- "$empcc" alpha "$src/examples/double_integrator_mpqp.json"

# solve: summary, checks, the output file only on success and with a known extension.
di=$src/examples/double_integrator_mpqp.json
expect 0 "^regions +9 " -- "$empcc" solve "$di" --samples 500 -o "$tmp/di.json"
expect 0 "uncovered" -- "$empcc" solve "$di" --samples 0
# Progress reaches stderr also when it is not a terminal (a log), and not with -q.
"$empcc" solve "$di" --samples 0 >/dev/null 2>"$tmp/progress.txt"
expect 0 "^  9 regions, done in" -- cat "$tmp/progress.txt"
"$empcc" generate "$di" -o "$tmp/di_progress" >/dev/null 2>"$tmp/stages.txt"
expect 0 "^  generate: odd symmetry: keeping the half theta\[1\] >= 0" -- cat "$tmp/stages.txt"
expect 0 "^  generate: building the point-location tree over 5 regions" -- cat "$tmp/stages.txt"
"$empcc" solve "$di" --samples 0 -q >/dev/null 2>"$tmp/quiet.txt"
expect 0 "^0 " -- wc -c "$tmp/quiet.txt"
expect 1 "only a certified partition" -- "$empcc" solve "$di" --no-certificate -o "$tmp/x.json"
expect 0 "0 not located, 0 laws off" -- "$empcc" solve "$di" --samples 500
[ -s "$tmp/di.json" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: no partition file"; }
expect 1 "must end in .json or .bin" -- "$empcc" solve "$di" -o "$tmp/di.txt"
[ ! -e "$tmp/di.txt" ] && [ ! -e "$tmp/di.txt.tmp" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: bad -o left a file"; }
expect 1 "--threads = 0" -- "$empcc" solve "$di" --threads 0
expect 1 "--time-limit = -1" -- "$empcc" solve "$di" --time-limit -1

# generate: the C controller of a small crane; same input, byte-identical files; strict
# compilers (as C++ from C++20 on: the tables' designated initialisers); bad options refused
# before anything is written.
small=$src/tests/data/crane_c5_vel10.json
expect 0 "^flash +[0-9]+ bytes" -- "$empcc" generate "$small" -o "$tmp/gen1" -q
# Its overshoot peaks at the horizon's last step: alpha's warning reaches generate, the header
# and simulate (below); the paper crane's (peak at step 79) does not warn.
expect 0 "^warning +alpha: the predicted overshoot peaks at the last of the p = 100 steps" -- \
  "$empcc" generate "$small" -o "$tmp/gen1" -q
expect 0 "^ \* Warning: the predicted overshoot peaks at the last of the p = 100 steps" -- cat "$tmp/gen1/crane_mpc.h"
"$empcc" alpha "$crane" | grep -q "^warning" && { fail=$((fail + 1)); echo "FAIL: the paper crane's alpha warns"; } || pass=$((pass + 1))
expect 0 "^tree +[0-9]+ nodes" -- "$empcc" generate "$small" -o "$tmp/gen2" -q
diff -r "$tmp/gen1" "$tmp/gen2" > /dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: generate is not deterministic"; }
expect 0 "written" -- "$empcc" generate "$small" -o "$tmp/gend" --real double --prefix ctl -q
expect 0 "flash +[0-9]+ bytes.*tables [0-9]+ \(.*; q31, " -- "$empcc" generate "$small" -o "$tmp/genq" --real q31 --prefix q -q
expect 0 "written" -- "$empcc" generate "$small" -o "$tmp/genq2" --real q31 --prefix q -q
diff -r "$tmp/genq" "$tmp/genq2" > /dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: generate --real q31 is not deterministic"; }
# From a partition file: the same controller as solving in place.
expect 0 "written" -- "$empcc" solve "$small" --samples 200 -q -o "$tmp/small.bin"
expect 0 "read from --partition" -- "$empcc" generate "$small" -o "$tmp/gen3" -q --partition "$tmp/small.bin"
diff -r "$tmp/gen1" "$tmp/gen3" > /dev/null && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --partition gives another controller"; }
for dir in "$tmp/gen1" "$tmp/gend" "$tmp/genq"; do
  for cc in "gcc -std=c99" "clang -std=c99" "g++ -x c++ -std=c++20" "clang++ -x c++ -std=c++20"; do
    if $cc -Wall -Wextra -Werror -pedantic -Wconversion -Wdouble-promotion -Wshadow -c "$dir"/*_mpc.c -o "$tmp/obj.o" 2> "$tmp/cc.txt"; then
      pass=$((pass + 1))
    else
      fail=$((fail + 1)); echo "FAIL: $cc on $dir"; head -5 "$tmp/cc.txt"
    fi
  done
  gcc -std=c99 -Wall -Wextra -Werror -pedantic "$dir"/example_main.c "$dir"/*_mpc.c -o "$tmp/example" && "$tmp/example" \
    && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: example_main in $dir"; }
done
# Only <stdint.h> and <stddef.h> from the C library, and every table static const with the prefix.
grep -h '#include <' "$tmp/gend"/*.c "$tmp/gend"/*.h "$tmp/genq"/*.c "$tmp/genq"/*.h | grep -vE '<(stdint|stddef)\.h>' && { fail=$((fail + 1)); echo "FAIL: libc include"; } || pass=$((pass + 1))
grep -E '^static const [a-z0-9_]+ ' "$tmp/gend/ctl_mpc.c" | grep -vE '^static const (ctl_real_t|int16_t|uint16_t|uint32_t|struct empcc_pwa) ctl_' && { fail=$((fail + 1)); echo "FAIL: table without prefix"; } || pass=$((pass + 1))
grep -E '^static const [a-z0-9_]+ ' "$tmp/genq/q_mpc.c" | grep -vE '^static const (q_real_t|int16_t|int64_t|uint16_t|uint32_t|struct empcc_pwa_q31) q_' && { fail=$((fail + 1)); echo "FAIL: q31 table without prefix"; } || pass=$((pass + 1))
# q31: integers only, no floating-point type in its tables and runtime code path.
cat "$tmp/genq/q_mpc.c" "$tmp/genq/q_mpc_config.h" | grep -vE '^ *(/?\*)' | grep -E '\b(float|double)\b' && { fail=$((fail + 1)); echo "FAIL: q31 controller has a float"; } || pass=$((pass + 1))
expect 1 "--prefix = '9x'" -- "$empcc" generate "$small" -o "$tmp/genbad" --prefix 9x
expect 1 "--real = half" -- "$empcc" generate "$small" -o "$tmp/genbad" --real half
[ ! -e "$tmp/genbad" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: bad generate options left output"; }
expect 2 "computed for another problem" -- "$empcc" generate "$small" -o "$tmp/genbad" --partition "$tmp/di.json"
# A partition file edited by hand (one law shifted by 100) or cut short: refused by its checksum.
sed '0,/"k0": 1.0,/s//"k0": 101.0,/' "$tmp/di.json" > "$tmp/di_edit.json"
cmp -s "$tmp/di.json" "$tmp/di_edit.json" && { fail=$((fail + 1)); echo "FAIL: the edit changed nothing"; } || pass=$((pass + 1))
expect 2 "di_edit.json: partition file damaged or edited \(its checksum does not match" -- "$empcc" generate "$di" -o "$tmp/genbad" --partition "$tmp/di_edit.json"
head -c 2000 "$tmp/small.bin" > "$tmp/short.bin"
expect 2 "short.bin: partition file damaged \(its checksum does not match" -- "$empcc" generate "$small" -o "$tmp/genbad" --partition "$tmp/short.bin"
[ ! -e "$tmp/genbad" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused partition left output"; }

# plot: a PNG of a slice; bad slices refused.
expect 0 "regions +9 of 9 cross the slice" -- "$empcc" plot "$di" -o "$tmp/di.png"
[ -s "$tmp/di.png" ] && [ "$(head -c 4 "$tmp/di.png" | tail -c 3)" = "PNG" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: no PNG"; }
expect 1 "--slice 0,0: two different parameter indices" -- "$empcc" plot "$di" -o "$tmp/bad.png" --slice 0,0
expect 1 "--slice x: two comma-separated" -- "$empcc" plot "$di" -o "$tmp/bad.png" --slice x
[ ! -e "$tmp/bad.png" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: bad plot left a file"; }

# verify: the controller against the online QP; refused for another file's controller, bad
# options (exit 1) and a missing directory (exit 2), naming them.
expect 0 "^written" -- "$empcc" generate "$di" -o "$tmp/gendi" --real double -q
expect 0 "^result +passed" -- "$empcc" verify "$di" "$tmp/gendi" --samples 2000 -q
expect 0 "^jog backward +1500 +1500 " -- "$empcc" verify "$small" "$tmp/gen1" --samples 500 --partition "$tmp/small.bin" -q
expect 2 "gendi: the controller was generated from another file \(input hash [0-9a-f]{16}, .*crane_c5_vel10.json has [0-9a-f]{16}\)" -- "$empcc" verify "$small" "$tmp/gendi"
expect 1 "--samples = 0: must satisfy 1 <= samples" -- "$empcc" verify "$di" "$tmp/gendi" --samples 0
expect 1 "--tol = -1.*must be a finite number > 0" -- "$empcc" verify "$di" "$tmp/gendi" --tol -1
expect 1 "--threads = 0" -- "$empcc" verify "$di" "$tmp/gendi" --threads 0
expect 2 "nonexistent: cannot read the controller directory" -- "$empcc" verify "$di" "$tmp/nonexistent"
expect 2 "computed for another problem" -- "$empcc" verify "$small" "$tmp/gen1" --partition "$tmp/di.json"
expect 1 "DIR is required" -- "$empcc" verify "$di"
# A box only partly feasible: the controller must say NO_REGION exactly where the QP is
# infeasible (a third of this 1-D box), not extend a neighbour's law there.
partly=$src/tests/data/partly_infeasible_mpqp.json
expect 0 "1 pieces of the box where the QP is infeasible" -- "$empcc" generate "$partly" -o "$tmp/genpartly" -q
expect 0 "^random +2000 +1[0-9]{3} +[0-9]{3} +0 +0 " -- "$empcc" verify "$partly" "$tmp/genpartly" --samples 2000 -q
# Odd symmetry: used where the problem has it (the double integrator, half the planes), said
# in the header either way; --no-symmetry keeps the full tables and is refused with a budget.
expect 0 "Symmetry: none \(the problem is not odd" -- cat "$tmp/genpartly/crane_mpc.h"
expect 0 "^symmetry +odd, u0\(-theta\) = -u0\(theta\): the tables cover theta\[1\] >= 0" -- \
  "$empcc" generate "$di" -o "$tmp/gendi_sym" -q --tables tree
expect 0 "^ \* Symmetry: the problem is odd" -- cat "$tmp/gendi_sym/crane_mpc.h"
"$empcc" generate "$di" -o "$tmp/gendi_full" -q --no-symmetry --tables tree > "$tmp/full.txt"
# the facts from the config header's macros (MIRROR 0: no symmetry used; N_PLANES)
n_planes() { sed -n 's/^#define CRANE_MPC_N_PLANES \([0-9]*\)$/\1/p' "$1/crane_mpc_config.h"; }
grep -q "^#define CRANE_MPC_MIRROR 0 " "$tmp/gendi_full/crane_mpc_config.h" && ! grep -q "^symmetry" "$tmp/full.txt" &&
  [ "$(grep -c '^static const' "$tmp/gendi_full/crane_mpc.c")" -gt 0 ] &&
  [ "$(n_planes "$tmp/gendi_full")" -gt "$(n_planes "$tmp/gendi_sym")" ] &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: --no-symmetry"; }
expect 0 "^result +passed" -- "$empcc" verify "$di" "$tmp/gendi_sym" --samples 2000 -q

# simulate: the jog under the explicit controller (loaded from gen1) and ZV; bad options refused.
expect 0 "explicit +[a-z_]+_mpc from .*gen1 \(float\): 0 of 1500 calls returned a non-zero status" -- \
  "$empcc" simulate "$small" --controller explicit,zv --explicit "$tmp/gen1" -o "$tmp/sim"
expect 0 "^warning +alpha: the predicted overshoot peaks at the last of the p = 100 steps" -- "$empcc" simulate "$small" --controller zv -o "$tmp/simzv"
# The metrics name the sway while the button is pressed, and why 95 % of alpha is never
# reached (a force weight so heavy that the payload settles at half of alpha).
expect 0 "^\| controller .*\| t to 95% of alpha \[s\] \| sway while pressed \[rad\] \|" -- cat "$tmp/sim/metrics.md"
expect 0 "^\| ZV input shaping \| [0-9.]+ \| [0-9.]+ \| [0-9. N/ms]+ \| [0-9.]+ \| 0\.0[0-9]+ \|" -- cat "$tmp/sim/metrics.md"
sed 's/"lambda_u": 1e-06/"lambda_u": 1e-3/' "$small" > "$tmp/heavy_weight.json"
expect 0 "\| MPC \(online QP\) \|.*\| never \(at most [1-8][0-9]\.[0-9] % of alpha while pressed\) \|" -- \
  "$empcc" simulate "$tmp/heavy_weight.json" --controller mpc -o "$tmp/simheavy"
# A controller whose sway-angle box is too narrow for the jog: the statuses are named.
sed 's/"dx_max": 0.5/"dx_max": 0.5, "domain": {"sway_angle": [-0.02, 0.02]}/' "$small" > "$tmp/narrow.json"
"$empcc" generate "$tmp/narrow.json" -o "$tmp/gennarrow" -q > /dev/null
expect 0 "of 1500 calls returned a non-zero status \([0-9]+ CLAMPED: theta outside the box, answered at its nearest point\)" -- \
  "$empcc" simulate "$tmp/narrow.json" --controller explicit --explicit "$tmp/gennarrow" -o "$tmp/simnarrow"
for f in explicit.csv zv.csv force.png overview.png metrics.md metrics.json; do
  [ -s "$tmp/sim/$f" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: simulate did not write $f"; }
done
[ "$(head -1 "$tmp/sim/zv.csv")" = "t,x,xdot,theta,thetadot,u,w1,payload_position,payload_velocity,overshoot" ] &&
  [ "$(wc -l < "$tmp/sim/zv.csv")" -eq 15002 ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: zv.csv"; }
printf '{"t_end": 5, "events": [{"t": 1, "button": "up"}]}' > "$tmp/bad_events.json"
expect 2 "bad_events.json: events\[0\].button = \"up\": must be \"forward\", \"backward\" or \"release\"" -- \
  "$empcc" simulate "$small" --controller zv --events "$tmp/bad_events.json" -o "$tmp/simbad"
expect 1 "--controller mpc,foo: 'foo' is not one of mpc, mpc_fixed, explicit, zv, all" -- \
  "$empcc" simulate "$small" --controller mpc,foo -o "$tmp/simbad"
# A crane file with a hoist: the script's hoist commands obeyed, the rope in the CSV, the metrics
# and a figure; hoist commands for a file without a hoist refused.
hoist=$src/examples/paper_crane_hoist.json
expect 0 "^\| ZV input shaping scheduled on l\(t\) \|.*\| 0\.500 - 3\.000 \|$" -- \
  "$empcc" simulate "$hoist" --events "$src/examples/jog_lowering.json" --controller zv -o "$tmp/simhoist"
[ "$(head -1 "$tmp/simhoist/zv.csv")" = "t,x,xdot,theta,thetadot,u,w1,payload_position,payload_velocity,overshoot,l" ] &&
  [ -s "$tmp/simhoist/rope_length.png" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: hoisting simulate"; }
# generate on a hoist file: a family; what it cannot be is refused, naming the option, before any work.
hrig=$src/tests/data/lab_rig_hoist.json
expect 1 "--real q31: a controller family .*is float or double" -- "$empcc" generate "$hrig" -o "$tmp/nofam" --real q31
expect 1 "--exact: a crane file with a hoist gets a family" -- "$empcc" generate "$hrig" -o "$tmp/nofam" --exact
expect 1 "--max-members = 1: must be >= 2" -- "$empcc" generate "$hrig" -o "$tmp/nofam" --max-members 1
expect 1 "--flash-budget = 900: below the family's own code" -- "$empcc" generate "$hrig" -o "$tmp/nofam" --flash-budget 900
[ ! -e "$tmp/nofam/empcc_manifest.txt" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused family left output"; }
# explore on a hoist file: the rope range against the references, the rule over full MPCs at the grid.
expect 0 "^The jog while lowering \(0\.3 -> 1\.2 m at 0\.3 m/s\).*Targets \(schedule\): " -- \
  "$empcc" explore "$hrig" -o "$tmp/exhoist" --max-candidates 2 --time-limit 5 -q
grep -q "^| MPC re-formed" "$tmp/exhoist/rope_range.md" && grep -q "^The jog while raising" "$tmp/exhoist/rope_range.md" &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: explore's rope_range.md lacks the runs"; }
expect 2 "jog_lowering.json: events\[1\]: a hoist command, but the crane file .* has no \"hoist\" section" -- \
  "$empcc" simulate "$small" --controller zv --events "$src/examples/jog_lowering.json" -o "$tmp/simbad"
expect 2 "gendi: the controller was generated from another file" -- \
  "$empcc" simulate "$small" --controller explicit --explicit "$tmp/gendi" -o "$tmp/simbad"
expect 2 "double_integrator_mpqp.json: --plant must be a crane file" -- \
  "$empcc" simulate "$small" --controller zv --plant "$di" -o "$tmp/simbad"
[ ! -e "$tmp/simbad" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: bad simulate left output"; }

# generate within a flash budget (the lab rig, three cheapest candidates): bad options refused
# naming them, nothing fitting is exit 3 with no controller written, a changed formulation
# file is refused by verify.
rig=$src/tests/data/lab_rig.json
expect 1 "--flash-budget and --no-symmetry exclude each other" -- "$empcc" generate "$rig" -o "$tmp/nobudget" --flash-budget 1000 --no-symmetry
expect 1 "--flash-budget and --exact exclude each other" -- "$empcc" generate "$rig" -o "$tmp/nobudget" --flash-budget 1000 --exact
expect 1 "--flash-budget = 0: must be >= 1" -- "$empcc" generate "$rig" -o "$tmp/nobudget" --flash-budget 0
expect 1 "--flash-budget: .*double_integrator_mpqp.json is not a crane file" -- "$empcc" generate "$di" -o "$tmp/nobudget" --flash-budget 1000
expect 1 "--max-candidates = -1: must be >= 0" -- "$empcc" generate "$rig" -o "$tmp/nobudget" --flash-budget 1000 --max-candidates -1
[ ! -e "$tmp/nobudget" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused generate left output"; }
expect 3 "no candidate formulation of .*lab_rig.json fits 100 bytes" -- \
  "$empcc" generate "$rig" -o "$tmp/tiny" --flash-budget 100 --max-candidates 3 --time-limit 5 -q
[ ! -e "$tmp/tiny/crane_mpc.c" ] && [ -s "$tmp/tiny/explore/explore.md" ] && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: nothing fits: a controller was written or the table was not"; }
expect 0 "^formulation +[a-z0-9-]+, the closest to the full MPC of [0-9]+ candidates within 32768 bytes" -- \
  "$empcc" generate "$rig" -o "$tmp/genrig" --flash-budget 32768 --max-candidates 3 --time-limit 5 -q
expect 0 "^full MPC .*lab_rig.json \(online, nonlinear crane\): 16 runs" -- "$empcc" verify "$rig" "$tmp/genrig" --samples 500 -q
expect 0 "^deciding bound +[a-z ']+; " -- "$empcc" verify "$rig" "$tmp/genrig" --samples 500 -q
expect 0 "^regenerated +identical" -- "$empcc" verify "$rig" "$tmp/genrig" --samples 500 -q
# Nothing within 2,200 bytes keeps the fit: the closest is written, said so loudly, verified
# (exit 0 only as verify passes); --strict writes nothing and exits 3.
expect 0 "warning: no candidate formulation of .*lab_rig.json within 2200 bytes keeps every bound of the fit" -- \
  "$empcc" generate "$rig" -o "$tmp/fallback" --flash-budget 2200 --max-candidates 4 --time-limit 5 -q
expect 0 "^result +passed" -- "$empcc" generate "$rig" -o "$tmp/fallback2" --flash-budget 2200 --max-candidates 4 --time-limit 5 -q
grep -q "OUTSIDE THE FIT" "$tmp/fallback/crane_mpc.h" && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: the header does not say the fit is not kept"; }
expect 3 "keeps every bound of the fit .*--strict: nothing written" -- \
  "$empcc" generate "$rig" -o "$tmp/strict" --flash-budget 2200 --max-candidates 4 --time-limit 5 -q --strict
[ ! -e "$tmp/strict/crane_mpc.c" ] && [ -s "$tmp/strict/explore/explore.md" ] && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: --strict wrote a controller, or no table"; }
expect 1 "--target cortex-m7: must be cortex-m4f, cortex-m0plus or other" -- "$empcc" generate "$rig" -o "$tmp/badtarget" --target cortex-m7
# A crane whose box is at its limits and whose own formulation fits: that formulation, in one
# command (its explicit controller clamps theta at the box, so its loop passes the limits a
# little beyond the unclamped online MPC's).
boxed=$src/tests/data/lab_rig_box_at_limits.json
expect 0 "^formulation +the file's own: [0-9]+ bytes of flash on cortex-m4f fit the budget of 32768" -- \
  "$empcc" generate "$boxed" -o "$tmp/boxed" --flash-budget 32768 -q
[ -s "$tmp/boxed/crane_mpc.c" ] && [ ! -e "$tmp/boxed/crane_formulation.json" ] && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: the box-at-limits crane got no controller of its own formulation"; }
expect 0 "^result +passed" -- "$empcc" verify "$boxed" "$tmp/boxed" --samples 2000 -q
# The flash counts the code: tables + code = the total, on the target named.
out=$("$empcc" generate "$boxed" -o "$tmp/boxed_m0" --target cortex-m0plus -q 2>&1)
total=$(sed -n 's/^flash *\([0-9]*\) bytes on cortex-m0plus: tables \([0-9]*\) .* + code \([0-9]*\) .*/\1 \2 \3/p' <<<"$out")
set -- $total
[ $# -eq 3 ] && [ "$1" -eq $(($2 + $3)) ] && [ "$3" -ge 7000 ] && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: flash line '$total' is not tables + code of the M0+ (its soft float)"; }
grep -q "^#define CRANE_MPC_CODE_BYTES_CORTEX_M4F [0-9]" "$tmp/boxed_m0/crane_mpc.h" && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: the header states no code figure"; }
# A script's initial sway: range-checked, naming the field.
printf '{"scripts": [{"name": "swing", "t_end": 5, "initial_sway": 0.9, "events": [{"t": 1, "button": "forward"}]}]}' > "$tmp/swing.json"
expect 2 "scripts\[0\].initial_sway = 0.9: must be within \[-0.5, 0.5\] rad" -- "$empcc" explore "$rig" -o "$tmp/swingx" --scripts "$tmp/swing.json" -q
# console: a reduced formulation's directory stands for its crane; the page's data names it.
expect 0 "^written +.*siterig/index.html" -- "$empcc" console "$tmp/genrig" -o "$tmp/siterig" -q
expect 0 "\"crane_file\": \".*crane_formulation.json\"" -- cat "$tmp/siterig/console_data.js"
sed -i 's/"dx_max": 0.1/"dx_max": 0.11/' "$tmp/genrig/crane_formulation.json"
expect 2 "crane_formulation.json differs from empcc_manifest.txt" -- "$empcc" verify "$rig" "$tmp/genrig" --samples 500 -q
expect 2 "crane_formulation.json differs from empcc_manifest.txt" -- "$empcc" console "$tmp/genrig" -o "$tmp/siterig2" -q
[ ! -e "$tmp/siterig2" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused console left output"; }

# Hostile input: option values past their bounds, JSON nested 80,000 deep, a key twice, a NUL
# byte with garbage after it; the emitted C refuses -ffast-math (NaN checks would be folded away).
expect 1 "--samples = -1: must satisfy 0 <= samples <= 10000000" -- "$empcc" solve "$di" --samples -1 -q
expect 1 "--samples = 100000000000: must satisfy 1 <= samples" -- "$empcc" verify "$di" "$tmp/gen1" --samples 100000000000 -q
expect 1 "--pixels = 1000000: must satisfy 16 <= pixels <= 4000" -- "$empcc" plot "$di" -o "$tmp/px.png" --pixels 1000000
{ head -c 80000 /dev/zero | tr '\0' '['; head -c 80000 /dev/zero | tr '\0' ']'; } > "$tmp/deep.json"
sed 's/"l": 1.5/"l": 1.5, "l": 0.05/' "$crane" > "$tmp/dupkey.json"
{ cat "$crane"; printf '\0garbage'; } > "$tmp/nul.json"
expect 2 "deep.json: invalid JSON: nested deeper than 64 levels" -- "$empcc" check "$tmp/deep.json"
expect 2 "dupkey.json: invalid JSON: key \"l\" appears twice in one object" -- "$empcc" check "$tmp/dupkey.json"
expect 2 "nul.json: invalid JSON: NUL byte at offset" -- "$empcc" check "$tmp/nul.json"
sed 's/"l": 1.5/"l": 1e-300/' "$crane" > "$tmp/tiny_l.json"
sed 's/"lambda2": 5e-4/"lambda2": 1.7e308/' "$crane" > "$tmp/huge_w.json"
expect 2 "crane.l = 1e-300: must satisfy 0.01 <= l <= 1000 m" -- "$empcc" qp "$tmp/tiny_l.json" --theta 0,0,0,0
expect 2 "the QP's H has an entry .*at most 1e\+150" -- "$empcc" solve "$tmp/huge_w.json" -q
# An output path that cannot be written is refused before the work (not after the solve).
for sub in generate explore simulate; do
  expect 2 "-o /dev/null/out: cannot be created \(/dev/null is not a writable directory\)" -- "$empcc" $sub "$crane" -o /dev/null/out
done
expect 2 "-o /dev/null/p.bin: cannot be created" -- "$empcc" solve "$di" -o /dev/null/p.bin -q
expect 2 "-o /dev/null/p.png: cannot be created" -- "$empcc" plot "$di" -o /dev/null/p.png
expect 2 "-o $crane: exists and is not a directory" -- "$empcc" generate "$di" -o "$crane" -q
cc=$(command -v cc || command -v gcc)
expect 1 "compile the controller without -ffast-math" -- "$cc" -ffast-math -c -o "$tmp/fm.o" -I"$tmp/gen1" "$tmp/gen1/crane_mpc.c"
expect 1 "compile the controller without -ffast-math" -- "$cc" -ffinite-math-only -c -o "$tmp/fm.o" -I"$tmp/gen1" "$tmp/gen1/crane_mpc.c"

# w1 only the operator's values: check says so, solve refuses it (one problem per value), a
# box without +-alpha is refused naming domain.w1, --partition is refused.
op=$src/tests/data/crane_c5_vel10_operator.json
sed 's/"dx_max": 0.5/"dx_max": 0.5, "domain": {"w1": [-0.5, 0.5]}/' "$op" > "$tmp/op_narrow.json"
expect 0 "reference operator \(w1 only 0 and \+-alpha" -- "$empcc" check "$op"
expect 2 "mpc.reference = \"operator\" is one problem per w1 value" -- "$empcc" solve "$op" -q
expect 2 "domain.w1 = \[-0.5, 0.5\] must hold -alpha and alpha = 0.684856 inside" -- "$empcc" generate "$tmp/op_narrow.json" -o "$tmp/opnarrow" -q
expect 1 "--partition .*: .*crane_c5_vel10_operator.json has mpc.reference = \"operator\"" -- \
  "$empcc" generate "$op" -o "$tmp/oppart" --exact --partition "$tmp/nonexistent.bin" -q
[ ! -e "$tmp/opnarrow" ] && [ ! -e "$tmp/oppart" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused operator-reference generate left output"; }

# A controller directory is untrusted: edited copies with their manifest rewritten (FNV-1a is
# no key). fnv FILE prints its FNV-1a 64 (with core/hash.hpp's offset basis); remanifest DIR
# rewrites DIR's manifest.
fnv() { python3 -c 'import sys
h = 1469598103934665603
for b in open(sys.argv[1], "rb").read(): h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
print("%016x" % h)' "$1"; }
remanifest() { local d=$1 f; : > "$d/m.new"; for f in $(awk '{print $2}' "$d/empcc_manifest.txt") ${2:-}; do
  echo "$(fnv "$d/$f")  $f" >> "$d/m.new"; done; mv "$d/m.new" "$d/empcc_manifest.txt"; }
# A constructor calling system(): verify and simulate refuse the directory, nothing runs.
cp -r "$tmp/gen1" "$tmp/ctor"
printf '\nint system(const char *);\n__attribute__((constructor)) static void pwn(void) { system("touch %s/PWNED"); }\n' "$tmp" >> "$tmp/ctor/crane_mpc.c"
remanifest "$tmp/ctor"
expect 2 "ctor: refused: the compiled controller has a section .init_array" -- "$empcc" verify "$small" "$tmp/ctor" --samples 100 -q
expect 2 "ctor: refused: the compiled controller has a section .init_array" -- \
  "$empcc" simulate "$small" --controller explicit --explicit "$tmp/ctor" -o "$tmp/simctor"
[ ! -e "$tmp/PWNED" ] && [ ! -e "$tmp/simctor" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a controller's constructor ran, or a refused simulate left output"; }
# The manifest cut to one line, then the force limit edited: refused before anything compiles.
cp -r "$tmp/gen1" "$tmp/cut"
grep CMakeLists.txt "$tmp/gen1/empcc_manifest.txt" > "$tmp/cut/empcc_manifest.txt"
sed -i 's/150.0f/200.0f/g' "$tmp/cut/crane_mpc.c" "$tmp/cut/crane_mpc_config.h"
expect 2 "cut: empcc_manifest.txt does not list crane_mpc.h" -- "$empcc" simulate "$small" --controller explicit --explicit "$tmp/cut" -o "$tmp/simcut"
# console: the same checks before a page is written (the controller's own formulation needs the
# crane file it was generated from); the page holds the controller compiled to WebAssembly.
expect 0 "^controller +crane_mpc from .*gen1 \(float, (tree|lattice)\).*WebAssembly [0-9]+ bytes" -- \
  "$empcc" console "$tmp/gen1" -o "$tmp/site1" --crane "$small" -q
for f in index.html console.js console.css console_data.js; do
  [ -s "$tmp/site1/$f" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: console wrote no $f"; }
done
expect 0 "\"controller_wasm\": \"AGFzbQEAAAA" -- cat "$tmp/site1/console_data.js"
expect 2 "gen1: the controller solves its input file's own formulation .*give --crane FILE" -- \
  "$empcc" console "$tmp/gen1" -o "$tmp/site_nocrane" -q
expect 2 "gen1: the controller was generated from another file" -- "$empcc" console "$tmp/gen1" -o "$tmp/site_di" --crane "$crane" -q
expect 2 "ctor: refused: the compiled controller has a section .init_array" -- \
  "$empcc" console "$tmp/ctor" -o "$tmp/site_ctor" --crane "$small" -q
expect 2 "cut: empcc_manifest.txt does not list crane_mpc.h" -- "$empcc" console "$tmp/cut" -o "$tmp/site_cut" --crane "$small" -q
[ ! -e "$tmp/PWNED" ] && [ ! -e "$tmp/site_nocrane" ] && [ ! -e "$tmp/site_di" ] && [ ! -e "$tmp/site_ctor" ] &&
  [ ! -e "$tmp/site_cut" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused console left output or ran code"; }
expect 1 "DIR is required" -- "$empcc" console -o "$tmp/site_none"
expect 2 "--crane .*double_integrator_mpqp.json: a generic mpQP file" -- "$empcc" console "$tmp/gen1" -o "$tmp/site_mpqp" --crane "$di" -q
expect 1 "--digits = 30: must satisfy 6 <= digits <= 17" -- "$empcc" simulate "$small" --digits 30 -o "$tmp/sim_digits"
# The input hash spoofed by a file name: an mpQP file with other bounds, named after the hash
# of the double integrator's file, gets a controller that verify refuses for the real file.
spoof="$tmp/x FNV-1a 64 of the file: $(fnv "$di").json"
sed 's/"theta_max": \[5, 5\]/"theta_max": [5, 4]/' "$di" > "$spoof"
cmp -s "$di" "$spoof" && { fail=$((fail + 1)); echo "FAIL: the spoof edit changed nothing"; } || pass=$((pass + 1))
expect 0 "^written" -- "$empcc" generate "$spoof" -o "$tmp/genspoof" -q
expect 2 "genspoof: the controller was generated from another file" -- "$empcc" verify "$di" "$tmp/genspoof" --samples 100 -q
# A reduced formulation with other force limits than FILE: tables generated from a copy of
# FILE with u = +-300 N, dressed as FILE's reduced controller. verify refuses it.
sed 's/"u_min": -150/"u_min": -300/; s/"u_max": 150/"u_max": 300/' "$small" > "$tmp/u300.json"
expect 0 "^written" -- "$empcc" generate "$tmp/u300.json" -o "$tmp/genu300" -q
cp "$tmp/u300.json" "$tmp/genu300/crane_formulation.json"
sed -i -e "s/_INPUT_HASH \"[0-9a-f]*\"/_INPUT_HASH \"$(fnv "$small")\"/; s/_FORMULATION_HASH \"\"/_FORMULATION_HASH \"$(fnv "$tmp/u300.json")\"/" \
  -e 's/_FORMULATION_FILE ""/_FORMULATION_FILE "crane_formulation.json"/' "$tmp/genu300/crane_mpc_config.h"
remanifest "$tmp/genu300" crane_formulation.json
expect 2 "crane_formulation.json is not a reduced formulation of .*crane_c5_vel10.json: limits.u_min = -300, the file's -150" -- \
  "$empcc" verify "$small" "$tmp/genu300" --samples 100 -q
# verify says whether the directory is what empcc makes of FILE.
expect 0 "^regenerated +identical: the files are byte for byte what empcc" -- "$empcc" verify "$di" "$tmp/gendi" --samples 100 -q
# Files on disk: temporaries are created exclusively, so a symlink planted at a name the writers
# once used is not written through; no input may lie in the output (refused before any work,
# nothing written); one run per output directory (its flock, held here by the shell on fd 9).
echo keep > "$tmp/victim.txt"
mkdir -p "$tmp/planted" "$tmp/simplanted"
ln -s "$tmp/victim.txt" "$tmp/planted/part.json.tmp"
ln -s "$tmp/victim.txt" "$tmp/simplanted/metrics.md.empcc-tmp"
expect 0 "^written +.*planted/part.json" -- "$empcc" solve "$di" --samples 0 -q -o "$tmp/planted/part.json"
expect 0 "metrics.md metrics.json in" -- "$empcc" simulate "$small" --controller zv -o "$tmp/simplanted"
[ "$(cat "$tmp/victim.txt")" = keep ] && [ -s "$tmp/planted/part.json" ] && grep -q "^| ZV input shaping" "$tmp/simplanted/metrics.md" &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a symlink at a temporary's name was written through"; }
# A symlink planted below the output directory (its explore or cache subdirectory, simulate's
# controller) is refused naming it, and nothing is written where it leads.
mkdir -p "$tmp/plantex" "$tmp/plantcache" "$tmp/plantsim" "$tmp/elsewhere"
ln -s "$tmp/elsewhere" "$tmp/plantex/explore"
ln -s "$tmp/elsewhere" "$tmp/plantcache/cache"
ln -s "$tmp/elsewhere" "$tmp/plantsim/controller"
expect 2 "plantex/explore: is a symbolic link inside the output directory .*plantex" -- \
  "$empcc" generate "$rig" -o "$tmp/plantex" --flash-budget 100 --max-candidates 3 --time-limit 5 -q
expect 2 "plantcache/cache: is a symbolic link inside the output directory .*plantcache" -- \
  "$empcc" explore "$rig" -o "$tmp/plantcache" --max-candidates 1 --time-limit 5 -q
expect 2 "plantsim/controller: is a symbolic link inside the output directory .*plantsim" -- \
  "$empcc" simulate "$small" --controller explicit -o "$tmp/plantsim"
[ -z "$(ls -A "$tmp/elsewhere")" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: written through a planted subdirectory symlink: $(ls "$tmp/elsewhere")"; }
mkdir -p "$tmp/inout"
cp "$di" "$tmp/inout/di.json"; cp "$rig" "$tmp/inout/explore.json"
printf '{"t_end": 5, "events": [{"t": 1, "button": "forward"}]}' > "$tmp/inout/events.json"
expect 2 "inout/di.json: an input of this run lies in the output directory -o .*inout, whose files the run replaces" -- \
  "$empcc" generate "$tmp/inout/di.json" -o "$tmp/inout" -q
expect 2 "inout/explore.json: an input of this run lies in the output directory" -- \
  "$empcc" explore "$tmp/inout/explore.json" -o "$tmp/inout" --max-candidates 1 --time-limit 5 -q
expect 2 "-o .*inout/di.json: is the input .*inout/di.json itself" -- "$empcc" solve "$tmp/inout/di.json" --samples 0 -q -o "$tmp/inout/di.json"
mkdir -p "$tmp/gf"; cp "$small" "$tmp/gf/crane_formulation.json"
expect 2 "gf/crane_formulation.json: an input of this run lies in the output directory" -- "$empcc" generate "$tmp/gf/crane_formulation.json" -o "$tmp/gf" -q
cmp -s "$small" "$tmp/gf/crane_formulation.json" && [ "$(ls "$tmp/gf" | wc -l)" -eq 1 ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: gf changed"; }
expect 2 "inout/p.bin: an input of this run lies in the output directory" -- "$empcc" generate "$di" -o "$tmp/inout" --partition "$tmp/inout/p.bin" -q
expect 2 "inout/events.json: an input of this run lies in the output directory" -- \
  "$empcc" simulate "$small" --controller zv --events "$tmp/inout/events.json" -o "$tmp/inout"
expect 2 "inout/di.json: an input of this run lies in the output directory" -- "$empcc" generate "$tmp/inout/../inout/di.json" -o "$tmp/inout/." -q
cmp -s "$di" "$tmp/inout/di.json" && cmp -s "$rig" "$tmp/inout/explore.json" && [ "$(ls "$tmp/inout" | wc -l)" -eq 3 ] &&
  pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: an input in the output was changed, or something written"; }
mkdir -p "$tmp/locked"
exec 9<"$tmp/locked"
flock -n 9 || echo "FAIL: cannot take the test's lock"
for sub in generate explore simulate; do
  expect 2 "-o .*locked: another empcc run is writing into .*locked \(it holds the directory's lock\)" -- "$empcc" $sub "$small" -o "$tmp/locked"
done
expect 2 "-o .*locked/p.json: another empcc run is writing into .*locked" -- "$empcc" solve "$di" --samples 0 -q -o "$tmp/locked/p.json"
exec 9<&-
[ -z "$(ls -A "$tmp/locked")" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused run wrote into the locked directory"; }
expect 0 "^written" -- "$empcc" generate "$di" -o "$tmp/locked" -q
# A failed rename names the system's reason (it once said "Success").
mkdir -p "$tmp/isdir/crane_mpc.h/inside"
expect 2 "crane_mpc.h: cannot rename the written file into place \(Is a directory\)" -- "$empcc" generate "$di" -o "$tmp/isdir" -q

# Numbers out of their field's range, refused where the file is read (they used to pass check,
# then abort GLPK, or give a meaningless alpha); a box too large for float tables is named.
sed 's/"Ts": 0.01/"Ts": 1e-300/' "$small" > "$tmp/ts_tiny.json"
sed 's/"mC": 38/"mC": 1e300/' "$small" > "$tmp/mc_huge.json"
sed 's/"xdot_max": 1.2/"xdot_max": 0/' "$small" > "$tmp/xdot0.json"
sed 's/"u_min": -150/"u_min": 0/' "$small" > "$tmp/umin0.json"
sed 's/"dx_max": 0.5/"dx_max": 1e-300/' "$small" > "$tmp/dx_tiny.json"
expect 2 "ts_tiny.json: mpc.Ts = 1e-300: must satisfy 0.0001 <= Ts <= 10 s" -- "$empcc" check "$tmp/ts_tiny.json"
expect 2 "mpc.Ts = 1e-300: must satisfy" -- "$empcc" solve "$tmp/ts_tiny.json" --samples 0 -q
expect 2 "mc_huge.json: crane.mC = 1e\+300: must satisfy 0.01 <= mC <= 1e\+06 kg" -- "$empcc" generate "$tmp/mc_huge.json" -o "$tmp/genhuge" -q
expect 2 "xdot0.json: limits.xdot_max = 0: must satisfy 0 < xdot_max <= 100 m/s" -- "$empcc" alpha "$tmp/xdot0.json"
expect 2 "xdot0.json: limits.xdot_max = 0: must satisfy" -- "$empcc" generate "$tmp/xdot0.json" -o "$tmp/genhuge" -q
expect 2 "umin0.json: limits.u_min = 0: must satisfy -1e\+08 <= u_min < 0 N" -- "$empcc" check "$tmp/umin0.json"
expect 2 "dx_tiny.json: dx_max = 1e-300: must satisfy 1e-06 <= dx_max <= 10000 m" -- "$empcc" alpha "$tmp/dx_tiny.json"
expect 1 "--dx-max: dx_max = 1e-300 m: must satisfy 1e-06 <= dx_max <= 10000 m" -- "$empcc" alpha "$small" --dx-max 1e-300
[ ! -e "$tmp/genhuge" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused crane file left output"; }
sed 's/"theta_min": \[-5, -5\]/"theta_min": [-1e6, -1e6]/; s/"theta_max": \[5, 5\]/"theta_max": [1e6, 1e6]/' "$di" > "$tmp/di_wide.json"
expect 2 "di_wide.json: the parameter box \(theta_min, theta_max; .*\) is too large for --real float tables: .*use --real double" -- \
  "$empcc" generate "$tmp/di_wide.json" -o "$tmp/diwide" -q
[ ! -e "$tmp/diwide" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a box too large left output"; }
expect 0 "^written" -- "$empcc" generate "$tmp/di_wide.json" -o "$tmp/diwide" -q --real double
# A partition that a fresh check fails is refused whatever its checksum (FNV-1a, recomputed
# here after the edit: anyone can): region 4 of the double integrator's binary partition with
# no facets, or with the box's four sides only (each named as a box facet). Exit 2 naming the
# file and the region; nothing written.
expect 0 "written" -- "$empcc" solve "$di" --samples 0 -q -o "$tmp/di.bin"
tamper_bin() {  # tamper_bin IN OUT MODE REGION: MODE nofacet | box
  python3 - "$@" <<'PY'
import json, struct, sys
src, dst, mode, k = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
b = open(src, 'rb').read()[:-8]
at = 8
def take(n):
    global at
    at += n
    return b[at - n:at]
n = struct.unpack('<Q', take(8))[0]; problem = json.loads(take(n))
n = struct.unpack('<Q', take(8))[0]; take(n)
d = len(problem['theta_min']); lo, hi = problem['theta_min'], problem['theta_max']
count = struct.unpack('<Q', take(8))[0]
out = bytearray(b[:at])
for i in range(count):
    na = struct.unpack('<I', take(4))[0]; active = take(2 * na)
    nf = struct.unpack('<I', take(4))[0]
    G = take(8 * nf * d); w = take(8 * nf); rest = take(8 * (2 * d + 2)); src_ = take(3 * nf)
    if i == k and mode == 'nofacet':
        nf, G, w, src_ = 0, b'', b'', b''
    elif i == k and mode == 'box':
        rows = []
        for c in range(d):
            rows += [(c, -1.0, -lo[c], 2 * c), (c, 1.0, hi[c], 2 * c + 1)]
        nf = len(rows)
        G = b''.join(struct.pack('<%dd' % d, *[s if j == c else 0.0 for j in range(d)]) for c, s, _, _ in rows)
        w = b''.join(struct.pack('<d', v) for _, _, v, _ in rows)
        src_ = b''.join(struct.pack('<BH', 2, idx) for _, _, _, idx in rows)
    out += struct.pack('<I', na) + active + struct.pack('<I', nf) + G + w + rest + src_
h = 1469598103934665603
for byte in out:
    h = ((h ^ byte) * 1099511628211) & 0xFFFFFFFFFFFFFFFF
open(dst, 'wb').write(bytes(out) + struct.pack('<Q', h))
PY
}
tamper_bin "$tmp/di.bin" "$tmp/di_same.bin" none 4
expect 0 "read from --partition" -- "$empcc" generate "$di" -o "$tmp/gen_di_same" -q --partition "$tmp/di_same.bin"
for mode in nofacet box; do
  tamper_bin "$tmp/di.bin" "$tmp/di_$mode.bin" $mode 4
  cmp -s "$tmp/di.bin" "$tmp/di_$mode.bin" && { fail=$((fail + 1)); echo "FAIL: the $mode edit changed nothing"; } || pass=$((pass + 1))
  expect 2 "--partition .*di_$mode.bin: region 4: it reaches beyond its active set's critical region" -- \
    "$empcc" generate "$di" -o "$tmp/gen_di_$mode" -q --partition "$tmp/di_$mode.bin"
  [ ! -e "$tmp/gen_di_$mode" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused partition left output"; }
done

# A poisoned explore cache: the chosen candidate's fidelity zeroed in DIR/explore/cache. The
# header states what was measured on the chosen controller (not 0 m, 0 N), and stderr says the
# entry is not trusted.
rig=$src/tests/data/lab_rig.json
expect 0 "^formulation " -- "$empcc" generate "$rig" -o "$tmp/rig" --flash-budget 32768 --max-candidates 5 --time-limit 5 -q
chosen=$(awk -F, 'NR > 1 && $NF == 1 { print $1 }' "$tmp/rig/explore/explore.csv")
entry=$(ls "$tmp/rig/explore/cache/"*"-$chosen.json")
python3 -c 'import json, sys; j = json.load(open(sys.argv[1])); j["fidelity"] = {k: 0 for k in j["fidelity"]}; json.dump(j, open(sys.argv[1], "w"))' "$entry"
expect 0 "warning: explore: candidate $chosen: its recorded overshoot_gap 0 differs from its controller's, .*not trusted" -- \
  "$empcc" generate "$rig" -o "$tmp/rig" --flash-budget 32768 --max-candidates 5 --time-limit 5 -q
grep -qE "at most 0 m from|\|u - u_full\| at most 0 N" "$tmp/rig/crane_mpc.h" && { fail=$((fail + 1)); echo "FAIL: the header states a poisoned cache's figures"; } || pass=$((pass + 1))
expect 0 "overshoot after a release: at most 0\.0[0-9]+ m" -- cat "$tmp/rig/crane_mpc.h"
# Hostile text (issue 31): names outside the name characters are refused naming the field; a
# file name (which may hold anything but '/' and NUL) stays text in the header's comment and
# in gnuplot, which runs no command from it (nor from an output path) and is run without a shell.
python3 - "$di" "$tmp" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
j["theta_names"][0] = "pos */ int injected_symbol = 1; /* x"
json.dump(j, open(sys.argv[2] + "/inject_c.json", "w"))
j = json.load(open(sys.argv[1]))
j["row_names"][1] = "a | b"
json.dump(j, open(sys.argv[2] + "/inject_md.json", "w"))
PY
expect 2 'theta_names\[0\] = "pos \*/ int injected_symbol = 1; /\* x": a name may hold only' -- "$empcc" generate "$tmp/inject_c.json" -o "$tmp/inject_c" -q
expect 2 'row_names\[1\] = "a \| b": a name may hold only' -- "$empcc" check "$tmp/inject_md.json"
[ ! -e "$tmp/inject_c" ] && pass=$((pass + 1)) || { fail=$((fail + 1)); echo "FAIL: a refused name left output"; }
mkdir -p "$tmp/hostile"
spoof=$'di\n * FNV-1a 64 of the file: 0123456789abcdef.json'
cp "$di" "$tmp/hostile/$spoof"
expect 0 "written" -- "$empcc" generate "$tmp/hostile/$spoof" -o "$tmp/hostile/gen"
for h in crane_mpc.h crane_mpc_config.h crane_mpc.c; do
  [ "$(grep -o 'FNV-1a 64 of the file: ' "$tmp/hostile/gen/$h" | wc -l)" -eq 1 ] && pass=$((pass + 1)) ||
    { fail=$((fail + 1)); echo "FAIL: the file name spells a second input hash in $h"; }
done
expect 0 "" -- "$cc" -std=c99 -Wall -Wextra -Werror -pedantic -c -I"$tmp/hostile/gen" "$tmp/hostile/gen/crane_mpc.c" -o "$tmp/hostile/gen.o"
sed 's/"c": 50/"c": 3/' "$crane" > "$tmp/hostile/c3\"; system \"touch PWNED1\"; #.json"
expect 0 "written" -- bash -c 'cd "$1" && "$2" plot "$3" -o c3.png --pixels 16' _ "$tmp/hostile" "$empcc" "c3\"; system \"touch PWNED1\"; #.json"
cp "$di" "$tmp/hostile/di"$'\nsystem "touch PWNED2"\n'"'\`touch PWNED3\`.json"
expect 0 "written" -- bash -c 'cd "$1" && "$2" plot "$3" -o "$4" --pixels 16' _ "$tmp/hostile" "$empcc" \
  "di"$'\nsystem "touch PWNED2"\n'"'\`touch PWNED3\`.json" "<touch PWNED4 '\$(touch PWNED5).png"
[ -s "$tmp/hostile/c3.png" ] && [ -s "$tmp/hostile/<touch PWNED4 '\$(touch PWNED5).png" ] && pass=$((pass + 1)) ||
  { fail=$((fail + 1)); echo "FAIL: plot wrote no PNG for a hostile file name"; }
# A crane file named after c3's input hash (its limits +-300 N) generates no controller that
# passes for c3's: the name cannot spell the header's marker.
c3=$tmp/hostile/c3.json
sed 's/"c": 50/"c": 3/' "$crane" > "$c3"
c3hash=$("$empcc" simulate "$c3" --explicit "$tmp/hostile/gen" --controller explicit -o "$tmp/hostile/sim0" 2>&1 | sed -n 's/.*c3.json has \([0-9a-f]\{16\}\).*/\1/p')
sed 's/"u_max": 150/"u_max": 300/; s/"u_min": -150/"u_min": -300/' "$c3" > "$tmp/hostile/x FNV-1a 64 of the file: $c3hash.json"
expect 0 "written" -- "$empcc" generate "$tmp/hostile/x FNV-1a 64 of the file: $c3hash.json" -o "$tmp/hostile/spoof"
expect 2 "the controller was generated from another file" -- "$empcc" simulate "$c3" --explicit "$tmp/hostile/spoof" --controller explicit -o "$tmp/hostile/sim1"
if ls "$tmp/hostile" | grep -q '^PWNED'; then fail=$((fail + 1)); echo "FAIL: gnuplot ran a command from a name: $(ls "$tmp/hostile" | grep '^PWNED')"; else pass=$((pass + 1)); fi

# A Hessian that is not positive definite is bad input (exit 2) for both file kinds, the
# message naming what sets it: the weights of a crane file, H of an mpQP file.
sed 's/"c": 50/"c": 100/; s/"lambda2": 5e-4, "lambda_u": 1e-6/"lambda2": 0, "lambda_u": 0/' "$crane" > "$tmp/npd_crane.json"
expect 2 "mpc.lambda2, mpc.lambda_u.*positive definite" -- "$empcc" check "$tmp/npd_crane.json"
sed 's/"H": \[\[9.02, 3.5\], \[3.5, 2.52\]\]/"H": [[1, 2], [2, 1]]/' "$src/examples/double_integrator_mpqp.json" > "$tmp/npd_mpqp.json"
expect 2 "H: the QP Hessian is not positive definite" -- "$empcc" check "$tmp/npd_mpqp.json"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
