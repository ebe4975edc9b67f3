#!/bin/sh
# One firmware test: prints the controller object's section sizes, checks that no soft double is
# linked, bounds the controller's stack and measures its code from the linked firmware, runs the
# firmware under QEMU; fails on any vector mismatch and when a stack or code figure exceeds the
# one the generated header states for the target.
#   run_firmware.sh SIZE OBJDUMP TARGET BUILD_DIR HEADER QEMU MACHINE_OPTIONS...
# TARGET names the header's figure (<PREFIX>_MPC_STACK_BYTES_<TARGET>); BUILD_DIR holds
# firmware.elf and the controller's build (controller/: libfw_mpc.a and the -fstack-usage file).
# -icount shift=0: every instruction advances the virtual clock by 1 ns, so SysTick counts them.
set -e
size=$1 objdump=$2 target=$3 bin=$4 header=$5
shift 5
here=$(dirname "$0")
"$size" -A "$bin/controller/libfw_mpc.a"

# Soft double: with an FPU the float controller (its near-plane test error-free float,
# empcc_pwa.h) and the test firmware use no double arithmetic, so none of libgcc's double
# routines may be linked; without one (__SOFTFP__) the near-plane test is soft double.
soft_double=$("$objdump" -t "$bin/firmware.elf" |
  grep -Eo '__aeabi_(c?d[a-z]+|[a-z0-9]+2d|d2[a-z0-9]+)|__[a-z]*df[a-z0-9]*' | sort -u | tr '\n' ' ')
echo "soft double routines linked into firmware.elf: ${soft_double:-none}"
if [ "$target" = CORTEX_M4F ] && [ -n "$soft_double" ]; then echo "FAIL: soft double linked on an FPU target"; exit 1; fi

# What the controller object calls from outside (libgcc): nothing with an FPU (float tables) or
# with q31 tables (integers only); soft float and double on the M0+ with float tables.
calls=$("$objdump" -t "$bin/controller/libfw_mpc.a" | awk '/\*UND\*/ { print $NF }' | sort -u | tr '\n' ' ')
echo "routines the controller calls: ${calls:-none}"
if grep -q '_MPC_U_FRAC_BITS' "$(dirname "$header")/fw_mpc_config.h" || [ "$target" = CORTEX_M4F ]; then
  [ -z "$calls" ] || { echo "FAIL: the controller calls libgcc routines on a target or number type that needs none"; exit 1; }
fi

stated=$(sed -n "s/^#define FW_MPC_STACK_BYTES_$target \([0-9][0-9]*\)$/\1/p" "$header")
[ -n "$stated" ] || { echo "FAIL: $header states no stack figure FW_MPC_STACK_BYTES_$target"; exit 1; }
# The worst case: the frame and the deepest chain of libgcc routines, from the disassembly; the
# frame must be the one GCC reports (-fstack-usage, "static": no variable part).
walk=$("$objdump" -d --no-show-raw-insn "$bin/firmware.elf" | awk -v root=fw_mpc_eval -f "$here/stack_bound.awk")
bound=$(echo "$walk" | head -n 1)
total=${bound%% *}
rest=${bound#* }
frame=${rest%% *}
chain=${rest#* }
su=$(sed -n 's/^.*:fw_mpc_eval\t\([0-9][0-9]*\)\tstatic$/\1/p' "$bin/controller/CMakeFiles/fw_mpc.dir/fw_mpc.c.su")
echo "stack, worst case: $total bytes per call (frame $frame, -fstack-usage $su; deepest chain $chain); fw_mpc.h states $stated"
[ "$frame" = "$su" ] || { echo "FAIL: the disassembly's frame of fw_mpc_eval is not -fstack-usage's"; exit 1; }
[ "$total" -le "$stated" ] || { echo "FAIL: the worst-case stack exceeds the header's figure"; exit 1; }

# The code's flash: the controller object's .text and every routine outside it that fw_mpc_eval
# can enter in the linked firmware (libgcc's soft float), against the header's figure.
stated_code=$(sed -n "s/^#define FW_MPC_CODE_BYTES_$target \([0-9][0-9]*\)$/\1/p" "$header")
[ -n "$stated_code" ] || { echo "FAIL: $header states no code figure FW_MPC_CODE_BYTES_$target"; exit 1; }
own=$("$size" -A "$bin/controller/libfw_mpc.a" | awk '$1 == ".text" { s += $2 } END { print s + 0 }')
nm=$(dirname "$size")/arm-none-eabi-nm
[ -x "$nm" ] || nm=arm-none-eabi-nm
defined=$("$nm" --defined-only "$bin/controller/libfw_mpc.a" | awk 'NF == 3 { print $3 }' | sort -u)
reached=$(echo "$walk" | sed -n 's/^reach://p')
lib=0
for f in $reached; do
  echo "$defined" | grep -qx "$f" && continue
  n=$("$nm" -S -t d "$bin/firmware.elf" | awk -v f="$f" '$4 == f { print $2 + 0; exit }')
  [ -n "$n" ] || { echo "FAIL: no size for $f in firmware.elf"; exit 1; }
  lib=$((lib + n))
done
code=$((own + lib))
echo "code: $code bytes ($own of the controller object's .text, $lib of the routines it calls); fw_mpc.h states $stated_code"
[ "$code" -le "$stated_code" ] || { echo "FAIL: the code exceeds the header's figure"; exit 1; }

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
