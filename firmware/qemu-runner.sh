#!/bin/sh
# Cargo runner: boots an ELF under QEMU with semihosting on stdout, UART0 unconnected.
# The m7 build (built into a target directory whose path contains `/m7/`, as `cargo xtask
# firmware` does, or with ISOLATOR_BUILD=m7) runs on mps2-an500, everything else on mps2-an386.
# `-icount shift=0,sleep=off` makes SysTick count 1 tick per 40 instructions.
elf="$1"; shift
case "${ISOLATOR_BUILD:-$elf}" in
  *m7*) machine=mps2-an500; cpu=cortex-m7 ;;
  *) machine=mps2-an386; cpu=cortex-m4 ;;
esac
exec timeout 120 qemu-system-arm -machine "$machine" -cpu "$cpu" -display none -monitor none \
  -serial null -icount shift=0,sleep=off -semihosting-config enable=on,target=native \
  -kernel "$elf" "$@"
