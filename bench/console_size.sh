#!/bin/sh
# The browser console's WebAssembly controller against the emitted C's flash on a Cortex-M4F
# (issue 36's target: within 2x). For each controller directory: empcc console's module size, and
# the controller object (<prefix>_mpc.c, arm-none-eabi-gcc -Os -mcpu=cortex-m4 -mfloat-abi=hard,
# as targets/ builds it) .text + .rodata + .data.
#   sh bench/console_size.sh EMPCC CRANE_FILE CTRL_DIR [CRANE_FILE CTRL_DIR ...]
set -e
empcc=$1; shift
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
echo "| controller | real, tables | WebAssembly module [B] | M4F object (text + rodata + data) [B] | ratio |"
echo "|---|---|---|---|---|"
while [ $# -ge 2 ]; do
  crane=$1; dir=$2; shift 2
  out=$("$empcc" console "$dir" -o "$tmp/site" --crane "$crane" -q)
  wasm=$(echo "$out" | sed -n 's/^controller .*WebAssembly \([0-9]*\) bytes$/\1/p')
  kind=$(echo "$out" | sed -n 's/^controller .*(\([a-z0-9]*, [a-z]*\)).*/\1/p')
  c=$(ls "$dir"/*_mpc.c | head -1)
  arm-none-eabi-gcc -std=c99 -Os -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -ffp-contract=off \
    -I "$dir" -c "$c" -o "$tmp/ctl.o"
  obj=$(arm-none-eabi-size -A "$tmp/ctl.o" | awk '$1 ~ /^\.(text|rodata|data)/ { s += $2 } END { print s }')
  echo "| $(basename "$dir") | $kind | $wasm | $obj | $(awk -v a="$wasm" -v b="$obj" 'BEGIN { printf "%.2f", a / b }') |"
  rm -rf "$tmp/site"
done
