/* STM32G474-class part (e.g. STM32G474RE): 512 KiB flash, 128 KiB SRAM (SRAM1 + SRAM2 + CCM
   SRAM aliased contiguously at 0x2000_0000). */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}

/* The stack grows down from the end of RAM towards the statics. Reserve at least 16 KiB for
   it: the link fails if .data + .bss leave less. */
_stack_reserve = 16K;
ASSERT(_stack_start - _stack_end >= _stack_reserve, "
ERROR(memory.x): statics leave less than the 16 KiB stack reservation");
