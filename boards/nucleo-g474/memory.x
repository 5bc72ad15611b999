/* STM32G474RE: 512 KiB flash (both banks), 128 KiB SRAM as one block (SRAM1 80 KiB + SRAM2
   16 KiB + CCM SRAM 32 KiB through its alias at 0x2001_8000). */
MEMORY
{
    FLASH : ORIGIN = 0x08000000, LENGTH = 512K
    RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
