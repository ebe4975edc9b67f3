/* Host-side sandbox, linked by empcc with a generated controller (never shipped): the process
 * in which empcc verify and simulate run a controller directory's code. A controller directory
 * is untrusted input, so before any of its code runs this process keeps only its socket
 * (fd 0) and a seccomp filter that allows read, write, exit and the vDSO clock's fallback;
 * anything else kills it. Code that ran before main (constructors, IFUNC resolvers) is refused
 * earlier, from the controller's object file (tools/native.cpp). EMPCC_SANDBOX=off in empcc's
 * environment (instrumenting with valgrind only) leaves the filter off.
 *
 * Protocol on fd 0, native byte order, one request at a time:
 *   request  uint32 op, uint32 n, then op's payload
 *   'I'      n = 0: reply n_theta; n = 1: reply n_theta, real (0 float, 1 double, 2 q31), Ts, alpha, u_min, u_max,
 *            u_safe, box_lo[n_theta], box_hi[n_theta] (doubles)
 *   'E'      n points of n_theta doubles: reply n pairs (status, u0) (doubles)
 *   'T'      uint32 calls, then n points: calls evaluations cycling over the points, reply the
 *            total and the largest single call in nanoseconds (doubles)
 *   'A'      n rope lengths (doubles): reply alpha at each (doubles; a controller for one rope
 *            length answers its alpha) */
#define _GNU_SOURCE
#include <linux/audit.h>
#include <linux/filter.h>
#include <linux/seccomp.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <time.h>
#include <unistd.h>

int empcc_host_n_theta(void);
int empcc_host_real_code(void);
double empcc_host_ts(void);
double empcc_host_alpha(void);
double empcc_host_alpha_at(double l);
double empcc_host_u_min(void);
double empcc_host_u_max(void);
double empcc_host_u_safe(void);
double empcc_host_box_lo(int i);
double empcc_host_box_hi(int i);
int empcc_host_eval(const double *theta, double *u0);

#if defined(__x86_64__)
#define RUNNER_ARCH AUDIT_ARCH_X86_64
#elif defined(__aarch64__)
#define RUNNER_ARCH AUDIT_ARCH_AARCH64
#else
#error "the controller sandbox knows the seccomp architecture of x86-64 and AArch64 only"
#endif

#define RUNNER_MAX_DOUBLES 65536 /* one batch; the parent sizes batches to fit */
static double runner_in[RUNNER_MAX_DOUBLES], runner_out[RUNNER_MAX_DOUBLES];
static volatile double runner_sink; /* the timed calls' results, so that they cannot be dropped */

static int runner_sandbox(void)
{
#define ALLOW(nr) BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, (nr), 0, 1), BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_ALLOW)
    struct sock_filter filter[] = {
        BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(struct seccomp_data, arch)),
        BPF_JUMP(BPF_JMP | BPF_JEQ | BPF_K, RUNNER_ARCH, 1, 0),
        BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_KILL_PROCESS),
        BPF_STMT(BPF_LD | BPF_W | BPF_ABS, offsetof(struct seccomp_data, nr)),
        ALLOW(__NR_read),
        ALLOW(__NR_write),
        ALLOW(__NR_exit),
        ALLOW(__NR_exit_group),
        ALLOW(__NR_clock_gettime),
        BPF_STMT(BPF_RET | BPF_K, SECCOMP_RET_KILL_PROCESS),
    };
#undef ALLOW
    struct sock_fprog prog;
    prog.len = (unsigned short)(sizeof filter / sizeof filter[0]);
    prog.filter = filter;
    if (prctl(PR_SET_NO_NEW_PRIVS, 1, 0, 0, 0) != 0) return -1;
    return prctl(PR_SET_SECCOMP, SECCOMP_MODE_FILTER, &prog, 0, 0);
}

static int runner_read(void *p, size_t n)
{
    char *c = (char *)p;
    while (n > 0) {
        const ssize_t k = read(0, c, n);
        if (k <= 0) return -1;
        c += k;
        n -= (size_t)k;
    }
    return 0;
}

static int runner_write(const void *p, size_t n)
{
    const char *c = (const char *)p;
    while (n > 0) {
        const ssize_t k = write(0, c, n);
        if (k <= 0) return -1;
        c += k;
        n -= (size_t)k;
    }
    return 0;
}

static double runner_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static int runner_info(void)
{
    const int d = empcc_host_n_theta();
    size_t k = 0;
    int i;
    if (d < 1 || 2 * (size_t)d + 8 > RUNNER_MAX_DOUBLES) return -1;
    runner_out[k++] = d;
    runner_out[k++] = empcc_host_real_code();
    runner_out[k++] = empcc_host_ts();
    runner_out[k++] = empcc_host_alpha();
    runner_out[k++] = empcc_host_u_min();
    runner_out[k++] = empcc_host_u_max();
    runner_out[k++] = empcc_host_u_safe();
    for (i = 0; i < d; ++i) runner_out[k++] = empcc_host_box_lo(i);
    for (i = 0; i < d; ++i) runner_out[k++] = empcc_host_box_hi(i);
    return runner_write(runner_out, k * sizeof(double));
}

static int runner_serve(uint32_t op, uint32_t n)
{
    const size_t d = (size_t)empcc_host_n_theta();
    uint32_t calls = 0, i;
    if (op == 'I' && n == 0) {
        runner_out[0] = (double)d;
        return runner_write(runner_out, sizeof(double));
    }
    if (op == 'I') return runner_info();
    if (op == 'A') {
        if (n == 0 || n > RUNNER_MAX_DOUBLES || runner_read(runner_in, (size_t)n * sizeof(double)) != 0) return -1;
        for (i = 0; i < n; ++i) runner_out[i] = empcc_host_alpha_at(runner_in[i]);
        return runner_write(runner_out, (size_t)n * sizeof(double));
    }
    if (op == 'T' && runner_read(&calls, sizeof calls) != 0) return -1;
    if (n == 0 || (size_t)n * (d > 2 ? d : 2) > RUNNER_MAX_DOUBLES) return -1;
    if (runner_read(runner_in, (size_t)n * d * sizeof(double)) != 0) return -1;
    if (op == 'E') {
        for (i = 0; i < n; ++i) runner_out[2 * i] = empcc_host_eval(runner_in + i * d, runner_out + 2 * i + 1);
        return runner_write(runner_out, 2 * (size_t)n * sizeof(double));
    }
    if (op == 'T') {
        double total = 0, worst = 0, u0 = 0;
        for (i = 0; i < calls; ++i) {
            const double t0 = runner_ns();
            empcc_host_eval(runner_in + (i % n) * d, &u0);
            {
                const double dt = runner_ns() - t0;
                total += dt;
                worst = dt > worst ? dt : worst;
            }
            runner_sink = u0;
        }
        runner_out[0] = total;
        runner_out[1] = worst;
        return runner_write(runner_out, 2 * sizeof(double));
    }
    return -1;
}

int main(void)
{
    uint32_t head[2];
    if (syscall(SYS_close_range, 1u, ~0u, 0u) != 0) return 3; /* fd 0 is the socket to empcc */
    {   /* EMPCC_SANDBOX=off: for valgrind, whose own system calls seccomp would stop (native.cpp) */
        const char *sandbox = getenv("EMPCC_SANDBOX");
        if (!(sandbox && strcmp(sandbox, "off") == 0) && runner_sandbox() != 0) return 3;
    }
    while (runner_read(head, sizeof head) == 0)
        if (runner_serve(head[0], head[1]) != 0) break;
    syscall(SYS_exit_group, 0); /* exit_group directly: no atexit handlers, no stdio flush */
    return 0;
}
