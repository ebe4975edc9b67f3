/* QEMU -M lm3s6965evb -cpu cortex-m0 (ARMv6-M, as the Cortex-M0+ build): 256 KB flash, 64 KB SRAM.
 * The controller's tables (184,516 bytes for c5_vel10) and the test vectors must fit the flash. */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 256K
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 64K
}
INCLUDE sections.ld
