/* test.c: runs fw_mpc_eval on the host-made vectors of fw_vectors.h, reports every mismatch, the
 * instructions per call and the stack used, and exits with 0 only if all vectors match and the
 * stack stays within the figure fw_mpc.h states for this target. A family (FW_MPC_FAMILY_N
 * defined) is called with each vector's rope length, the selection and every member evaluated
 * counted in its instructions, and fw_mpc_alpha is checked too; its header states no stack
 * (run_firmware.sh bounds it from the members' and its own frame).
 *
 * Instructions are counted with SysTick under QEMU -icount shift=0, where every instruction
 * advances the virtual clock by 1 ns: a tick is then a fixed number P of instructions, calibrated
 * below. QEMU models no cycles, so these are instructions, not cycles. */
#include "board.h"
#include "fw_mpc.h"
#include "fw_vectors.h"

/* u0 must equal the host's exactly (+0 = -0): the host and both targets run the same IEEE
 * single operations in the same order, without fused multiply-add (-ffp-contract=off) and
 * without flush-to-zero (the reset state of the FPSCR), and the host's SSE, the FPv4-SP as QEMU
 * emulates it and libgcc's soft-float all round correctly to nearest. q31 tables (FW_MPC_U_FRAC_BITS
 * defined) are integer arithmetic, exact everywhere. */
#ifdef FW_MPC_U_FRAC_BITS
#define Q31 1
#else
#define Q31 0
#endif

/* A family's call takes the rope length after theta. */
#ifdef FW_MPC_FAMILY_N
#define FAMILY 1
#define ROPE_PARAM fw_real_t rope,
#define ROPE_ARG(l) l,
#else
#define FAMILY 0
#define ROPE_PARAM
#define ROPE_ARG(l)
#endif

/* Words painted below main's frame: more than the figure stated. */
#define STACK_PAINTED 2048 /* a lattice's frame holds every law's value */
/* The worst stack per call that the generated header states for this target. */
#if FAMILY
#define STACK_STATED (4 * STACK_PAINTED) /* none stated: only what the painting can see */
#elif defined(__ARM_ARCH_6M__)
#define STACK_STATED FW_MPC_STACK_BYTES_CORTEX_M0PLUS
#elif defined(__ARM_ARCH_7EM__)
#define STACK_STATED FW_MPC_STACK_BYTES_CORTEX_M4F
#endif
#ifndef STACK_STATED
#error "fw_mpc.h states no stack figure for this target"
#endif
#if !FAMILY && STACK_STATED >= 4 * STACK_PAINTED
#error "paint more of the stack than fw_mpc.h states"
#endif

static char line[128];
static unsigned len;

static void put_s(const char *s)
{
    while (*s && len + 2 < sizeof line) line[len++] = *s++;
}

static void put_u(uint32_t v)
{
    char d[10];
    unsigned n = 0;
    do d[n++] = (char)('0' + v % 10); while (v /= 10);
    while (n && len + 2 < sizeof line) line[len++] = d[--n];
}

static void put_x(uint32_t v)
{
    int shift;
    put_s("0x");
    for (shift = 28; shift >= 0 && len + 2 < sizeof line; shift -= 4)
        line[len++] = "0123456789abcdef"[(v >> shift) & 0xFu];
}

static void end_line(void)
{
    line[len++] = '\n';
    line[len] = 0;
    sh_write0(line);
    len = 0;
}

/* The vectors carry theta and u0 as 32-bit patterns of fw_real_t (float or int32_t). */
static fw_real_t from_bits(uint32_t u)
{
    union {
        uint32_t u;
        fw_real_t f;
    } x;
    x.u = u;
    return x.f;
}

static uint32_t to_bits(fw_real_t f)
{
    union {
        uint32_t u;
        fw_real_t f;
    } x;
    x.f = f;
    return x.u;
}

/* The function measured: fw_mpc_eval or the empty function, through the same code. */
static int (*volatile callee)(const fw_real_t *theta, ROPE_PARAM fw_real_t *u0);

static int empty_eval(const fw_real_t *theta, ROPE_PARAM fw_real_t *u0)
{
    (void)theta;
#if FAMILY
    (void)rope;
#endif
    (void)u0;
    return 0;
}

/* SysTick ticks of reps calls (it counts down, modulo 2^24). */
static uint32_t ticks_of_calls(const fw_real_t *theta, ROPE_PARAM uint32_t reps)
{
    fw_real_t u0;
    uint32_t t0 = SYST_CVR, k;
    for (k = 0; k < reps; ++k) callee(theta, ROPE_ARG(rope) &u0);
    return (t0 - SYST_CVR) & 0xFFFFFFu;
}

/* Instructions per call of callee at theta beyond the empty function's (t_empty ticks of 16 reps
 * calls): ticks * P / reps - t_empty * P / (16 reps), rounded. */
static uint32_t instructions_per_call(const fw_real_t *theta, ROPE_PARAM uint32_t reps, uint32_t t_empty, uint32_t p)
{
    return (uint32_t)((16ull * ticks_of_calls(theta, ROPE_ARG(rope) reps) * p - (uint64_t)t_empty * p + 8 * reps) /
                      (16ull * reps));
}

/* SysTick ticks of a loop of n iterations of 2 instructions each. (GCC passes ARMv6-M inline
 * assembly in divided syntax, where subs does not exist.) */
static uint32_t ticks_of_loop(uint32_t n)
{
    uint32_t t0 = SYST_CVR;
    __asm__ volatile(".syntax unified\n1:\tsubs %0, %0, #1\n\tbne 1b" : "+l"(n) : : "cc");
    return (t0 - SYST_CVR) & 0xFFFFFFu;
}

/* The worst case no vector reaches: every plane test on a path of the tree's depth falls back to
 * the near-plane test (float: empcc_below_exactly; q31: the residues' 16 more bits). A chain of
 * FW_VEC_TREE_DEPTH nodes through the same runtime, each plane through theta (float: b = a theta
 * error-free, split into b and its residue; q31: B = A x exactly), so every first test lands
 * within its bound. Generic operands, as soft float and soft double (M0+) take data-dependent
 * paths (zeros and exact results are faster). A family's chain is of its most plane tests per
 * call (FW_MPC_TREE_DEPTH, every member evaluated), without the selection; none without tests. */
#if FW_VEC_TREE_DEPTH > 0
#define EMPCC_INDEX uint16_t
#define EMPCC_N_THETA FW_MPC_N_THETA
#if Q31
#define EMPCC_Q31 1
#else
#define EMPCC_REAL fw_real_t
#endif
#include "empcc_pwa.h"

static fw_real_t chain_theta[FW_MPC_N_THETA];
static uint16_t chain_tree[2 * FW_VEC_TREE_DEPTH + 2];

/* Both sides of node i lead on (the next node at offset 2 (i + 1)); the last node's to law 0. */
static void make_chain_tree(void)
{
    unsigned i;
    for (i = 0; i < FW_VEC_TREE_DEPTH; ++i) {
        chain_tree[2 * i] = (uint16_t)(i << 2 | (i + 1 < FW_VEC_TREE_DEPTH ? EMPCC_NODE_NEXT_BELOW : EMPCC_NODE_LEAVES));
        chain_tree[2 * i + 1] = (uint16_t)(i + 1 < FW_VEC_TREE_DEPTH ? 2 * (i + 1) : 0);
    }
}

/* The fields both chains' tables share (their structs differ in the plane tables). */
#define CHAIN_COMMON(c)                        \
    do {                                       \
        (c).box_lo = chain_lo;                 \
        (c).box_hi = chain_hi;                 \
        (c).planes = chain_planes;             \
        (c).plane_residues = chain_residues;   \
        (c).tree = chain_tree;                 \
        (c).laws = chain_law;                  \
        (c).n_tree = 2 * FW_VEC_TREE_DEPTH;    \
        (c).n_laws = 1;                        \
        (c).depth = FW_VEC_TREE_DEPTH;         \
        (c).mirror = 2; /* theta[1] < 0: the call mirrors theta first */ \
    } while (0)

/* The chain's plane coefficient j of node i, in [-0.45, 0.55]. */
static float chain_coefficient(unsigned i, unsigned j) { return (float)(1 + (i * 7 + j * 3) % 11) / 11.0f - 0.45f; }

#if Q31
static int16_t chain_planes[2 * FW_VEC_TREE_DEPTH * FW_MPC_N_THETA];
static int32_t chain_law[2 * FW_MPC_N_THETA + 2];
static int64_t chain_b[FW_VEC_TREE_DEPTH];
static int16_t chain_residues[FW_VEC_TREE_DEPTH * (FW_MPC_N_THETA + 1)];
static int32_t chain_lo[FW_MPC_N_THETA], chain_hi[FW_MPC_N_THETA];
static struct empcc_pwa_q31 chain;

static void make_chain(void)
{
    unsigned i, j;
    for (j = 0; j < FW_MPC_N_THETA; ++j) {
        chain_theta[j] = (int32_t)((j % 2 ? -0.37f : 0.61f) * (float)(j + 1) / (float)FW_MPC_N_THETA * 0x1p29f) + 12345;
        chain_lo[j] = -(1 << 29);
        chain_hi[j] = 1 << 29;
        chain_law[j] = (int32_t)(0x1p27f * 0.3f * (float)(j + 1)) + 777;
        chain_law[FW_MPC_N_THETA + j] = 1000003 * (int32_t)(j + 1);
    }
    chain_law[2 * FW_MPC_N_THETA] = 1234567;
    chain_law[2 * FW_MPC_N_THETA + 1] = 29;
    for (i = 0; i < FW_VEC_TREE_DEPTH; ++i) {
        int64_t b = 0;
        for (j = 0; j < FW_MPC_N_THETA; ++j) {
            const int16_t hi = (int16_t)(chain_coefficient(i, j) * 0x1p12f), lo = (int16_t)(4321 - 1000 * (int)j);
            const int32_t a = hi * 65536 + lo;
            chain_planes[2 * (i * FW_MPC_N_THETA + j)] = hi;
            chain_planes[2 * (i * FW_MPC_N_THETA + j) + 1] = lo;
            b += (int64_t)a * -chain_theta[j]; /* the tree sees theta mirrored */
            chain_residues[i * (FW_MPC_N_THETA + 1) + j] = (int16_t)(1000 * (int)j - 1717);
        }
        chain_b[i] = b;
        chain_residues[i * (FW_MPC_N_THETA + 1) + FW_MPC_N_THETA] = 2345;
    }
    make_chain_tree();
    CHAIN_COMMON(chain);
    chain.plane_b = chain_b;
    chain.u_min = -(1 << 30);
    chain.u_max = 1 << 30;
}

static int chain_eval(const fw_real_t *theta, ROPE_PARAM fw_real_t *u0)
{
#if FAMILY
    (void)rope;
#endif
    return empcc_pwa_q31_eval(&chain, theta, u0);
}
#else
#define ROW (FW_MPC_N_THETA + 1)
static fw_real_t chain_planes[FW_VEC_TREE_DEPTH * ROW];
static int16_t chain_residues[FW_VEC_TREE_DEPTH * ROW];
static fw_real_t chain_lo[FW_MPC_N_THETA], chain_hi[FW_MPC_N_THETA], chain_law[2 * FW_MPC_N_THETA + 1];
static struct empcc_pwa chain;

static void make_chain(void)
{
    unsigned i, j;
    for (j = 0; j < FW_MPC_N_THETA; ++j) {
        chain_theta[j] = (j % 2 ? -0.37f : 0.61f) * (fw_real_t)(j + 1) / (fw_real_t)FW_MPC_N_THETA;
        chain_lo[j] = -2;
        chain_hi[j] = 2;
        chain_law[j] = 0.3f * (fw_real_t)(j + 1);
        chain_law[FW_MPC_N_THETA + 1 + j] = 0.1f;
    }
    chain_law[FW_MPC_N_THETA] = 1.7f;
    for (i = 0; i < FW_VEC_TREE_DEPTH; ++i) {
        fw_real_t *a = chain_planes + i * ROW;
        fw_real_t b = 0, b_lo = 0, e_prod, e_sum, residue;
        for (j = 0; j < FW_MPC_N_THETA; ++j) {
            a[j] = chain_coefficient(i, j);
            /* the tree sees theta mirrored */
            b = empcc_two_sum(b, empcc_two_prod(a[j], -chain_theta[j], &e_prod), &e_sum);
            b_lo += e_prod + e_sum;
        }
        a[FW_MPC_N_THETA] = empcc_two_sum(b, b_lo, &residue); /* |b| < 2: |residue| <= 2^-24 */
        chain_residues[i * ROW + FW_MPC_N_THETA] = (int16_t)(residue / 0x1p-38f);
    }
    make_chain_tree();
    CHAIN_COMMON(chain);
    chain.u_min = -1000;
    chain.u_max = 1000;
    chain.plane_tol = 1e-3f;
    chain.plane_err = 1; /* far above any rounding bound: every test goes on to the near-plane test */
    chain.residue_scale = 0x1p-38f;
}

static int chain_eval(const fw_real_t *theta, ROPE_PARAM fw_real_t *u0)
{
#if FAMILY
    (void)rope;
#endif
    return empcc_pwa_eval(&chain, theta, u0);
}
#endif
#endif /* FW_VEC_TREE_DEPTH > 0 */

static uint32_t cost[FW_VEC_N], sorted[FW_VEC_N], got_u0[FW_VEC_N];
static uint8_t got_status[FW_VEC_N];
#if FAMILY
static uint32_t got_alpha[FW_VEC_N];
#endif

int main(void)
{
    const uint32_t cal = 65536;
    uint32_t p, dt, reps, reps_empty, t_empty, i, k, n_mismatch = 0, n_identical = 0, worst = 0, stack;
    uint32_t *sp, *w;
    fw_real_t theta[FW_MPC_N_THETA], u0;
#if FAMILY
    uint32_t n_alpha_mismatch = 0;
#endif
#if FW_VEC_TREE_DEPTH > 0
    uint32_t all_exact;
#endif

    put_s("firmware test: ");
    put_u(FW_VEC_N);
#if FAMILY
    put_s(" vectors of fw_mpc_eval, a family of ");
    put_u(FW_MPC_FAMILY_N);
    put_s(" (" FW_MPC_SCHEDULING ", at most ");
    put_u(FW_VEC_TREE_DEPTH);
    put_s(" plane tests), u0 and alpha tolerance 0");
#else
    put_s(" vectors of fw_mpc_eval (tree depth ");
    put_u(FW_VEC_TREE_DEPTH);
    put_s("), u0 tolerance 0");
#endif
    end_line();

    /* Instructions per tick P, from two loop lengths (their difference cancels the reads). Each
     * count is within one tick, so P * dt is within 2 P of the 2 cal instructions when SysTick
     * counts instructions; otherwise (no -icount) no whole P is, and the test stops. */
    SYST_CSR = 4; /* the processor clock (the reference clock may be absent), stopped */
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5; /* running, no interrupt */
    dt = ticks_of_loop(1024 + cal) - ticks_of_loop(1024);
    p = dt ? (2 * cal + dt / 2) / dt : 0;
    if (p == 0 || p * dt + 2 * p < 2 * cal || p * dt > 2 * cal + 2 * p) {
        put_s("SysTick is not an instruction counter: run QEMU with -icount shift=0");
        end_line();
        return 2;
    }
    /* Each tick count is within one tick of the truth, so ticks * P / reps is within P / reps of
     * the instructions per call, plus F / reps for the F < 8 instructions around the loop. With
     * reps = 4 (P + 8), and the empty function measured 16 times as often, the error is under
     * 1/4 + 1/64 instruction: rounding gives the exact count. */
    reps = 4 * (p + 8);
    reps_empty = 16 * reps;
    put_s("SysTick: ");
    put_u(p);
    put_s(" instructions per tick; ");
    put_u(reps);
    put_s(" calls per vector measured");
    end_line();

    callee = empty_eval;
    for (k = 0; k < FW_MPC_N_THETA; ++k) theta[k] = 0;
    t_empty = ticks_of_calls(theta, ROPE_ARG(1) reps_empty);

    /* Stack: paint below this frame, then find the deepest word the calls overwrote (the results
     * are checked after, so that the reporting's stack is not counted). */
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (w = sp - STACK_PAINTED; w < sp; ++w) *w = 0xdeadbeefu;
    for (i = 0; i < FW_VEC_N; ++i) {
        for (k = 0; k < FW_MPC_N_THETA; ++k) theta[k] = from_bits(fw_vectors[i].theta[k]);
        got_status[i] = (uint8_t)fw_mpc_eval(theta, ROPE_ARG(from_bits(fw_vectors[i].rope)) &u0);
        got_u0[i] = to_bits(u0);
#if FAMILY
        got_alpha[i] = to_bits(fw_mpc_alpha(from_bits(fw_vectors[i].rope)));
#endif
    }
    for (w = sp - STACK_PAINTED; w < sp && *w == 0xdeadbeefu; ++w) {}
    stack = (uint32_t)(sp - w) * 4;

    for (i = 0; i < FW_VEC_N; ++i) {
        const struct fw_vector *v = &fw_vectors[i];
        n_identical += got_u0[i] == v->u0;
        if (got_status[i] != v->status || !(from_bits(got_u0[i]) == from_bits(v->u0))) { /* +0 = -0 */
            ++n_mismatch;
            put_s("MISMATCH vector ");
            put_u(i);
            put_s(" (");
            put_s(fw_vec_kind_name[v->kind]);
            put_s("): status ");
            put_u(got_status[i]);
            put_s(" expected ");
            put_u(v->status);
            put_s(", u0 ");
            put_x(got_u0[i]);
            put_s(" expected ");
            put_x(v->u0);
            end_line();
        }
#if FAMILY
        if (got_alpha[i] != v->alpha) { /* bit for bit */
            ++n_alpha_mismatch;
            put_s("MISMATCH alpha of vector ");
            put_u(i);
            put_s(" at l ");
            put_x(v->rope);
            put_s(": ");
            put_x(got_alpha[i]);
            put_s(" expected ");
            put_x(v->alpha);
            end_line();
        }
#endif
    }

    callee = fw_mpc_eval;
    for (i = 0; i < FW_VEC_N; ++i) {
        for (k = 0; k < FW_MPC_N_THETA; ++k) theta[k] = from_bits(fw_vectors[i].theta[k]);
        cost[i] = instructions_per_call(theta, ROPE_ARG(from_bits(fw_vectors[i].rope)) reps, t_empty, p);
        if (cost[i] > cost[worst]) worst = i;
    }
#if FW_VEC_TREE_DEPTH > 0
    make_chain();
    callee = chain_eval;
    all_exact = instructions_per_call(chain_theta, ROPE_ARG(1) reps, t_empty, p);
    if (chain_eval(chain_theta, ROPE_ARG(1) &u0) != EMPCC_STATUS_OK) {
        put_s("the all-exact chain did not end in its leaf");
        end_line();
        return 2;
    }
#endif

    put_s("instructions per call beyond an empty function's, by kind: n, median, max");
    end_line();
    for (k = 0; k < sizeof fw_vec_kind_name / sizeof fw_vec_kind_name[0]; ++k) {
        uint32_t n = 0, j;
        for (i = 0; i < FW_VEC_N; ++i) {
            if (fw_vectors[i].kind != k) continue;
            for (j = n++; j > 0 && sorted[j - 1] > cost[i]; --j) sorted[j] = sorted[j - 1];
            sorted[j] = cost[i];
        }
        if (!n) continue;
        put_s("  ");
        put_s(fw_vec_kind_name[k]);
        put_s(": ");
        put_u(n);
        put_s(", median ");
        put_u(sorted[(n - 1) / 2]);
        put_s(", max ");
        put_u(sorted[n - 1]);
        end_line();
    }
    put_s("worst case: ");
    put_u(cost[worst]);
    put_s(" instructions, vector ");
    put_u(worst);
    put_s(" (");
    put_s(fw_vec_kind_name[fw_vectors[worst].kind]);
#if FAMILY
    put_s(", plane tests ");
    put_u(fw_vectors[worst].depth);
    put_s(", members evaluated ");
    put_u(fw_vectors[worst].members);
    put_s(", l ");
    put_x(fw_vectors[worst].rope);
#else
    put_s(", depth ");
    put_u(fw_vectors[worst].depth);
#endif
    put_s(")");
    end_line();
#if FW_VEC_TREE_DEPTH > 0
    put_s("every test redone exactly (a chain of depth ");
    put_u(FW_VEC_TREE_DEPTH);
    put_s(FAMILY ? ", without the selection): " : "): ");
    put_u(all_exact);
    put_s(" instructions");
    end_line();
#endif
    put_s("stack, painted: ");
    put_u(stack);
#if FAMILY
    put_s(" bytes per call (the deepest over all vectors); fw_mpc.h states none (a family)");
#else
    put_s(" bytes per call (the deepest over all vectors); fw_mpc.h states ");
    put_u(STACK_STATED);
#endif
    end_line();
    put_u(n_mismatch);
    put_s(" mismatches in ");
    put_u(FW_VEC_N);
    put_s(" vectors; u0 bit-identical to the host's in ");
    put_u(n_identical);
#if FAMILY
    put_s("; alpha mismatches ");
    put_u(n_alpha_mismatch);
#endif
    end_line();
    if (stack > STACK_STATED) {
        put_s("FAIL: the stack exceeds the header's figure");
        end_line();
        return 3;
    }
#if FAMILY
    n_mismatch += n_alpha_mismatch;
#endif
    return n_mismatch != 0;
}
