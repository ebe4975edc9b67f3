#!/bin/sh
# One firmware test: prints the controller object's section sizes, checks that no soft double is
# linked, bounds the controller's stack and measures its code from the linked firmware, runs the
# firmware under QEMU; fails on any vector mismatch and when a stack or code figure exceeds the
# one the generated header states for the target.
#   run_firmware.sh SIZE OBJDUMP TARGET BUILD_DIR HEADER QEMU MACHINE_OPTIONS...
# TARGET names the header's figure (<PREFIX>_MPC_STACK_BYTES_<TARGET>); BUILD_DIR holds
# firmware.elf and the controller's build (controller/: libfw_mpc.a and the -fstack-usage files).
# -icount shift=0: every instruction advances the virtual clock by 1 ns, so SysTick counts them.
#
# A family (its fw_mpc_config.h names FW_MPC_FAMILY_MEMBERS): each member's stack and code are
# held to its own header's figures; the family's stack is its frame and the deepest member's
# (the members are the only targets of its indirect calls), and the family object fw_mpc.c.obj
# (its code and tables, .text + .rodata + .data) is held to family_code_bound(members), which the
# program named by $FW_FAMILY_CODE_BOUND prints (targets/family_code_bound.cpp).
set -e
size=$1 objdump=$2 target=$3 bin=$4 header=$5
shift 5
here=$(dirname "$0")
ctl=$(dirname "$header")
lib=$bin/controller/libfw_mpc.a
"$size" -A "$lib"
members=$(sed -n 's/^#define FW_MPC_FAMILY_MEMBERS "\(.*\)"$/\1/p' "$ctl/fw_mpc_config.h")

# Soft double: with an FPU the float controller (its near-plane test error-free float,
# empcc_pwa.h) and the test firmware use no double arithmetic, so none of libgcc's double
# routines may be linked; without one (__SOFTFP__) the near-plane test is soft double.
soft_double=$("$objdump" -t "$bin/firmware.elf" |
  grep -Eo '__aeabi_(c?d[a-z]+|[a-z0-9]+2d|d2[a-z0-9]+)|__[a-z]*df[a-z0-9]*' | sort -u | tr '\n' ' ')
echo "soft double routines linked into firmware.elf: ${soft_double:-none}"
if [ "$target" = CORTEX_M4F ] && [ -n "$soft_double" ]; then echo "FAIL: soft double linked on an FPU target"; exit 1; fi

# What the controller object calls from outside (libgcc): nothing with an FPU (float tables) or
# with q31 tables (integers only); soft float and double on the M0+ with float tables.
calls=$("$objdump" -t "$lib" | awk '/\*UND\*/ { print $NF }' | sort -u | tr '\n' ' ')
for m in $members; do calls=$(echo "$calls" | tr ' ' '\n' | grep -vx "${m}_mpc_eval" | tr '\n' ' ') || true; done
calls=$(echo $calls)
echo "routines the controller calls: ${calls:-none}"
if grep -q '_MPC_U_FRAC_BITS' "$ctl/fw_mpc_config.h" || [ "$target" = CORTEX_M4F ]; then
  [ -z "$calls" ] || { echo "FAIL: the controller calls libgcc routines on a target or number type that needs none"; exit 1; }
fi

disassembly=$("$objdump" -d --no-show-raw-insn "$bin/firmware.elf")
nm=$(dirname "$size")/arm-none-eabi-nm
[ -x "$nm" ] || nm=arm-none-eabi-nm
defined=$("$nm" --defined-only "$lib" | awk 'NF == 3 { print $3 }' | sort -u)

# The worst-case stack of the function $1 (its source $2 in the library, the indirect calls'
# targets $3): the frame and the deepest chain of callees, from the disassembly; the frame must
# be the one GCC reports (-fstack-usage, "static": no variable part). Sets walk, total.
stack_of() {
  walk=$(echo "$disassembly" | awk -v root="$1" -v indirect_targets="$3" -f "$here/stack_bound.awk")
  bound=$(echo "$walk" | head -n 1)
  total=${bound%% *}
  rest=${bound#* }
  frame=${rest%% *}
  chain=${rest#* }
  su=$(sed -n "s/^.*:$1\t\([0-9][0-9]*\)\tstatic\$/\1/p" "$bin/controller/CMakeFiles/fw_mpc.dir/$2.su")
  echo "stack, worst case: $total bytes per call of $1 (frame $frame, -fstack-usage $su; deepest chain $chain)"
  [ "$frame" = "$su" ] || { echo "FAIL: the disassembly's frame of $1 is not -fstack-usage's"; exit 1; }
}

# Bytes of section(s) $2 (a regular expression) of the object $1 in the library.
object_bytes() {
  "$size" -A "$lib" | awk -v obj="$1" -v sec="$2" '
    /^[^ ]+ +\(ex / { cur = $1; sub(/:$/, "", cur); next }
    cur == obj && $1 ~ ("^(" sec ")$") { s += $2 }
    END { print s + 0 }'
}

# The code of the function $1 and what it can enter ($walk's reach): the .text of the objects $2
# and every routine outside the library it reaches in the linked firmware (libgcc's soft float).
# Sets own, libgcc, code.
code_of() {
  own=0
  for o in $2; do own=$((own + $(object_bytes "$o" '\.text'))); done
  libgcc=0
  for f in $(echo "$walk" | sed -n 's/^reach://p'); do
    echo "$defined" | grep -qx "$f" && continue
    n=$("$nm" -S -t d "$bin/firmware.elf" | awk -v f="$f" '$4 == f { print $2 + 0; exit }')
    [ -n "$n" ] || { echo "FAIL: no size for $f in firmware.elf"; exit 1; }
    libgcc=$((libgcc + n))
  done
  code=$((own + libgcc))
}

# The header $1's figure $2 (<PREFIX>_MPC_<figure>_<TARGET>).
stated() {
  s=$(sed -n "s/^#define $2_$target \([0-9][0-9]*\)\$/\1/p" "$1")
  [ -n "$s" ] || { echo "FAIL: $1 states no figure $2_$target"; exit 1; }
  echo "$s"
}

# A controller's stack and code against its header's figures: $1 its prefix, $2 its header.
check_controller() {
  guard=$(echo "$1" | tr a-z A-Z)
  stated_stack=$(stated "$2" "${guard}_MPC_STACK_BYTES") || { echo "$stated_stack"; exit 1; }
  stack_of "$1_mpc_eval" "$1_mpc.c" ""
  echo "  $(basename "$2") states $stated_stack"
  [ "$total" -le "$stated_stack" ] || { echo "FAIL: the worst-case stack of $1 exceeds its header's figure"; exit 1; }
  # The code's flash: the controller object's .text and every routine outside it that it can
  # enter in the linked firmware (libgcc's soft float), against the header's figure.
  stated_code=$(stated "$2" "${guard}_MPC_CODE_BYTES") || { echo "$stated_code"; exit 1; }
  code_of "$1_mpc_eval" "$1_mpc.c.obj"
  echo "code of $1: $code bytes ($own of the controller object's .text, $libgcc of the routines it calls); $(basename "$2") states $stated_code"
  [ "$code" -le "$stated_code" ] || { echo "FAIL: the code of $1 exceeds its header's figure"; exit 1; }
}

if [ -z "$members" ]; then
  check_controller fw "$header"
else
  evals=""
  objects=fw_mpc.c.obj
  member_stack=0
  members_code=0
  for m in $members; do
    check_controller "$m" "$ctl/${m}_mpc.h"
    [ "$total" -gt "$member_stack" ] && member_stack=$total
    members_code=$((members_code + stated_code))
    evals="$evals ${m}_mpc_eval"
    objects="$objects ${m}_mpc.c.obj"
  done
  stack_of fw_mpc_eval fw_mpc.c "$evals"
  echo "  the family's own frame and the deepest member's ($member_stack bytes)"
  [ -n "$FW_FAMILY_CODE_BOUND" ] || { echo "FAIL: FW_FAMILY_CODE_BOUND names no program"; exit 1; }
  n=$(echo $members | wc -w)
  family_bound=$("$FW_FAMILY_CODE_BOUND" "$n")
  family_text=$(object_bytes fw_mpc.c.obj '\.text')
  family_own=$(object_bytes fw_mpc.c.obj '\.text|\.rodata|\.data')
  echo "the family object fw_mpc.c.obj: $family_own bytes ($family_text of .text, the rest its tables); family_code_bound($n) = $family_bound"
  [ "$family_own" -le "$family_bound" ] || { echo "FAIL: the family's own code and tables exceed family_code_bound"; exit 1; }
  # The generator's flash counts each member's code figure and family_code_bound: the whole
  # family's code (libgcc's routines that only the scheduling calls included) must fit them.
  code_of fw_mpc_eval "$objects"
  echo "code of the family: $code bytes ($own of the objects' .text, $libgcc of the routines they call); the members' headers and family_code_bound state $((members_code + family_bound))"
  [ "$code" -le $((members_code + family_bound)) ] || { echo "FAIL: the family's code exceeds what its flash counts"; exit 1; }
fi

# The firmware checks the vectors and its painted high-water mark against the header's figure;
# what it paints must also lie within the bound.
rc=0
out=$(timeout 240 "$@" -icount shift=0 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -kernel "$bin/firmware.elf" 2>&1) || rc=$?
echo "$out"
painted=$(echo "$out" | sed -n 's/^stack, painted: \([0-9][0-9]*\) bytes.*/\1/p')
[ -n "$painted" ] || { echo "FAIL: the firmware reported no stack figure"; exit 1; }
[ "$painted" -le "$total" ] || { echo "FAIL: the painted stack exceeds the worst-case bound"; exit 1; }
exit $rc
