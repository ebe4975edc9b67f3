/* Sections of the test firmware, shared by the per-machine scripts (which define FLASH and RAM). */
ENTRY(reset_handler)

SECTIONS
{
    .text : {
        KEEP(*(.vectors))   /* at the start of FLASH: the core reads SP and PC from there at reset */
        *(.text*)
        *(.rodata*)
    } > FLASH

    .ARM.exidx : { *(.ARM.exidx*) } > FLASH   /* libgcc's unwind index */

    .data : {
        fw_data_start = .;
        *(.data*)
        . = ALIGN(4);
        fw_data_end = .;
    } > RAM AT > FLASH
    fw_data_load = LOADADDR(.data);

    .bss (NOLOAD) : {
        fw_bss_start = .;
        *(.bss*)
        *(COMMON)
        . = ALIGN(4);
        fw_bss_end = .;
    } > RAM

    fw_stack_top = ORIGIN(RAM) + LENGTH(RAM);
}
