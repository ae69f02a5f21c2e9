/* QEMU mps2-an386 (Cortex-M4F): code in the 4 MB SSRAM1 at 0x0, data in SSRAM2/3 at
   0x20000000. The regions are sized like a mid-range MCU (512 KiB flash, 64 KiB RAM) so that
   a budget overrun shows as a link error, not a silent hang. build.rs copies this file to
   OUT_DIR/memory.x (a memory.x in the package root would shadow the copy). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}
