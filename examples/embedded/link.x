/* A Cortex-M4F with 256 KiB of flash and 64 KiB of RAM (e.g. an STM32F4).
   The program keeps its state on the stack: .data and .bss must be empty,
   so the reset handler needs no copy or zeroing loop. */
MEMORY
{
  FLASH : ORIGIN = 0x08000000, LENGTH = 256K
  RAM   : ORIGIN = 0x20000000, LENGTH = 64K
}

ENTRY(reset);
EXTERN(VECTORS);

SECTIONS
{
  .vector_table ORIGIN(FLASH) :
  {
    LONG(ORIGIN(RAM) + LENGTH(RAM));   /* initial stack pointer */
    KEEP(*(.vector_table.exceptions));
  } > FLASH

  .text : { *(.text .text.*); } > FLASH
  .rodata : { *(.rodata .rodata.*); } > FLASH
  .data : { *(.data .data.*); } > RAM AT > FLASH
  .bss (NOLOAD) : { *(.bss .bss.*); } > RAM
  /* written before read: needs no initialization */
  .uninit (NOLOAD) : { *(.uninit .uninit.*); } > RAM

  /DISCARD/ : { *(.ARM.exidx .ARM.exidx.* .ARM.extab.*); }
}

ASSERT(SIZEOF(.data) == 0, "this example initializes no .data: keep state on the stack");
ASSERT(SIZEOF(.bss) == 0, "this example zeroes no .bss: keep state on the stack");
