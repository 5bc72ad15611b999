/* QEMU `mps2-an386` (Arm MPS2 with the AN386 FPGA image: Cortex-M4 with FPU), as QEMU models it
   (hw/arm/mps2.c, same map as AN385):
     0x0000_0000  4 MiB  ZBT SSRAM1  (code; `-kernel` loads the ELF there, vectors at 0)
     0x2000_0000  4 MiB  ZBT SSRAM2&3
     0x2100_0000 16 MiB  PSRAM
   Code and constants go to SSRAM1 as to a flash. RAM is cut to the 128 KiB of the STM32G474-class
   part the firmware targets (firmware-image/memory.x), so the stack lives in a part-sized RAM.
   The recorded traces (several MiB) go to PSRAM in their own section: they are test input, not
   firmware, and would not fit a real part's flash. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
  TRACE : ORIGIN = 0x21000000, LENGTH = 16M
}

SECTIONS
{
  .trace : ALIGN(4)
  {
    KEEP(*(.trace .trace.*));
  } > TRACE
} INSERT AFTER .rodata;
