#!/bin/sh
# Prints the section sizes of the controller object, then runs the test firmware under QEMU; the
# exit status is the firmware's (0: every vector matched).
#   run_firmware.sh SIZE CONTROLLER_LIB FIRMWARE_ELF QEMU MACHINE_OPTIONS...
# -icount shift=0: every instruction advances the virtual clock by 1 ns, so SysTick counts them.
set -e
size=$1 lib=$2 elf=$3
shift 3
"$size" -A "$lib"
exec timeout 240 "$@" -icount shift=0 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -kernel "$elf"
