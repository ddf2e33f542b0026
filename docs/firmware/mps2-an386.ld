/* Linker script for QEMU's mps2-an386 (ARM MPS2 board, AN386 FPGA image: Cortex-M4 with FPU).
 *
 * Memory map (QEMU hw/arm/mps2.c, Arm AN386): ZBT SSRAM1, 4 MiB at 0x00000000, holds the vector table and
 * code (the core fetches its initial SP and reset vector from address 0); ZBT SSRAM2/3, 4 MiB at
 * 0x20000000, holds .data, .bss and the stack (full descending, from the top). No heap: nothing here
 * calls malloc, and the generated code never allocates.
 */
MEMORY
{
    CODE (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM  (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

ENTRY(Reset_Handler)

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(8);
    } > CODE

    .ARM.exidx :
    {
        *(.ARM.exidx .ARM.exidx.* .gnu.linkonce.armexidx.*)
    } > CODE

    /* Initialised data: linked in RAM, loaded after the code, copied by Reset_Handler. */
    .data :
    {
        __data_start__ = .;
        *(.data .data.*)
        . = ALIGN(8);
        __data_end__ = .;
    } > RAM AT > CODE
    __data_load__ = LOADADDR(.data);

    .bss (NOLOAD) :
    {
        __bss_start__ = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(8);
        __bss_end__ = .;
    } > RAM

    end = __bss_end__;
    __stack_top__ = ORIGIN(RAM) + LENGTH(RAM);
}
