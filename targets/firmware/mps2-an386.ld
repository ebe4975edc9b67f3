/* QEMU -M mps2-an386 (Cortex-M4 with FPU): code in ZBT SSRAM1 at 0 (4 MB; QEMU loads the ELF
 * there and the core boots from it), data and stack in ZBT SSRAM2/3 (4 MB). */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 4M
}
INCLUDE sections.ld
