/* The part of the mps2 memory map the firmware may use. QEMU's mps2-an386/-an500 have 4 MiB
   at 0x0000_0000 (executable, used as flash) and 4 MiB of RAM at 0x2000_0000; these regions
   are kept at the size of a small STM32F4/F7 part so that the link fails long before the
   firmware would not fit one. The project budgets (flash <= 48 KiB, static RAM <= 16 KiB,
   stack <= 4 KiB) are checked by `cargo xtask firmware`. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
