/* startup.c: vector table, reset handler and semihosting of the test firmware (no libc). */
#include "board.h"

/* From the linker script. */
extern uint32_t fw_data_load[], fw_data_start[], fw_data_end[], fw_bss_start[], fw_bss_end[], fw_stack_top[];
int main(void);
void reset_handler(void);
static void unexpected_exception(void);

/* The initial stack pointer, then the 15 system exceptions; no interrupt is enabled. */
struct vector_table {
    uint32_t *initial_sp;
    void (*handler[15])(void);
};
__attribute__((section(".vectors"), used)) static const struct vector_table vectors = {
    fw_stack_top,
    {reset_handler, unexpected_exception, unexpected_exception, unexpected_exception,
     unexpected_exception, unexpected_exception, unexpected_exception, unexpected_exception,
     unexpected_exception, unexpected_exception, unexpected_exception, unexpected_exception,
     unexpected_exception, unexpected_exception, unexpected_exception}};

void reset_handler(void)
{
    const uint32_t *src = fw_data_load;
    uint32_t *dst;
#if defined(__ARM_FP)
    /* CP10 and CP11 (the FPU) to full access: the first float instruction faults otherwise. */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
    for (dst = fw_data_start; dst < fw_data_end; ++dst) *dst = *src++;
    for (dst = fw_bss_start; dst < fw_bss_end; ++dst) *dst = 0;
    sh_exit(main());
}

static int semihost(int op, const void *arg)
{
    int r;
    __asm__ volatile("mov r0, %1\n\tmov r1, %2\n\tbkpt 0xab\n\tmov %0, r0"
                     : "=r"(r)
                     : "r"(op), "r"(arg)
                     : "r0", "r1", "memory");
    return r;
}

void sh_write0(const char *s) { semihost(0x04, s); }

void sh_exit(int status)
{
    /* ADP_Stopped_ApplicationExit with the status: SYS_EXIT (0x18) on A32/T32 cannot pass one. */
    const uint32_t block[2] = {0x20026u, (uint32_t)status};
    semihost(0x20, block);
    for (;;) {}
}

/* A fault (e.g. a float instruction with the FPU off) ends the test with its exception number. */
static void unexpected_exception(void)
{
    static char msg[] = "unexpected exception ??\n";
    uint32_t n;
    __asm__ volatile("mrs %0, ipsr" : "=r"(n));
    msg[21] = (char)('0' + n / 10);
    msg[22] = (char)('0' + n % 10);
    sh_write0(msg);
    sh_exit(100 + (int)n);
}
