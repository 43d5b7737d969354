/* STM32G474RE (RM0440 §2.2, §5, "Flash memory organization"): 512 KB flash at 0x08000000 in
   dual-bank mode (OPTR.DBANK = 1, the factory setting): bank 1 at 0x08000000, bank 2 at
   0x08040000, 128 pages of 2 KB each. SRAM1 (80 KB) and SRAM2 (16 KB) are contiguous at
   0x20000000. CCM SRAM (32 KB at 0x10000000) is left free for now.

   Code and constants live in bank 1 only: an erase or program of a bank stalls every fetch from
   that bank, and the controller store (controller_store.hpp) writes bank 2 while the control ISR
   runs. Bank 2 pages 0..3 (0x08040000..0x08041FFF) hold the store's two slots; the rest of bank 2
   is unused. No output section may be placed outside FLASH and RAM, so the linker refuses code
   that would reach bank 2. */
MEMORY
{
  FLASH (rx)  : ORIGIN = 0x08000000, LENGTH = 256K
  STORE (r)   : ORIGIN = 0x08040000, LENGTH = 8K
  RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 96K
}
STACK_SIZE = 8K;
INCLUDE sections.ld
