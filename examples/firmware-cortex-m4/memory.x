/* ARM MPS2 FPGA image AN386 (Cortex-M4), as modelled by QEMU's `mps2-an386`
   (hw/arm/mps2.c: AN385/AN386 share the map):
   - ZBT SSRAM1 at 0x0000_0000, 4 MB: code + read-only data (the "flash"; QEMU loads the ELF here)
   - ZBT SSRAM2/3 at 0x2000_0000, 4 MB: .data, .bss, stack (the stack grows down from the top) */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
