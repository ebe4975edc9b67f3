/* board.h: what the test firmware's startup (startup.c) offers the test (test.c). */
#ifndef FW_BOARD_H
#define FW_BOARD_H

#include <stdint.h>

/* Semihosting (the debugger, here QEMU, services a bkpt 0xab): */
void sh_write0(const char *s);                              /* SYS_WRITE0: print s */
void sh_exit(int status) __attribute__((noreturn));         /* SYS_EXIT_EXTENDED: end, exit status */

/* SysTick (the same on ARMv6-M and ARMv7-M): a 24-bit down counter. */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

#endif
