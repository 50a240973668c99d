#!/bin/sh
# Generated from isolator_link::builds (firmware/link/src/builds.rs) by `cargo xtask firmware`;
# edit the table there, not this file (`cargo test -p xtask` checks that it is current).
# Cargo runner: boots an ELF under QEMU with semihosting on stdout, UART0 unconnected.
# The `m7` build (an ELF whose path contains its name, as `cargo xtask firmware` builds it
# into firmware/target/<build>/, or ISOLATOR_BUILD=<build>) runs on its machine, everything
# else as `m4f` on mps2-an386.
elf="$1"; shift
case "${ISOLATOR_BUILD:-$elf}" in
  *m7*) machine=mps2-an500; cpu=cortex-m7 ;;
  *) machine=mps2-an386; cpu=cortex-m4 ;;
esac
exec timeout 120 qemu-system-arm -machine "$machine" -cpu "$cpu" -serial null \
  -display none -monitor none -icount shift=0,sleep=off -semihosting-config enable=on,target=native \
  -kernel "$elf" "$@"
