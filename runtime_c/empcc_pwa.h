/*
 * empcc runtime: evaluates an explicit MPC first-move law stored as a point-location tree, or
 * as a lattice (max-min) of its affine laws (hand-written C99, valid C++; the generated
 * controller supplies the tables).
 *
 * Two parts, guarded separately:
 *   the status bits and the tree's node kinds, always: the one definition of them (a generated
 *     <prefix>_mpc.h includes this file for the status bits and names them <PREFIX>_MPC_*;
 *     empcc's C++ side reads both here too);
 *   the evaluator, only where a generated <prefix>_mpc.c asks for one: it defines
 *     EMPCC_REAL     its real type (float or double), or EMPCC_Q31 for fixed point (int32_t
 *                    theta and u0, empcc_pwa_q31_eval),
 *     EMPCC_INDEX    an unsigned integer type wide enough for every node and leaf code,
 *     EMPCC_N_THETA  the number of parameters,
 *     EMPCC_LATTICE  the laws' count, for lattice tables (no tree): u0 = max over the terms of
 *                    the min over each term's laws, on the feasible set its planes bound,
 *   and includes it again (the tree walk's helpers are shared by both evaluators).
 * Everything here is static, so several controllers can share one program. No malloc, no
 * libc, no recursion; the tree walk is bounded by the stored depth, the lattice by its tables.
 */
#ifndef EMPCC_PWA_STATUS_H
#define EMPCC_PWA_STATUS_H

/* Status bits returned by the evaluation. */
#define EMPCC_STATUS_OK 0          /* theta inside the box, u0 from the law of its region */
#define EMPCC_STATUS_CLAMPED 1     /* theta was outside the box and clamped into it */
#define EMPCC_STATUS_NO_REGION 2   /* theta outside the feasible set: u0 = u_safe */
#define EMPCC_STATUS_NONFINITE 4   /* NaN or Inf in theta: u0 = u_safe */
#define EMPCC_STATUS_BAD_TABLE 8   /* the walk did not end in a leaf (corrupted tables): u0 = u_safe */

/* A node of the tree at offset o: tree[o] = plane << 2 | kind, tree[o + 1] = x, and
 *   EMPCC_NODE_NEXT_BELOW   the child for a theta <= b is the next node (o + 2), x the other's code
 *   EMPCC_NODE_NEXT_ABOVE   the child for a theta > b is the next node, x the other's code
 *   EMPCC_NODE_LEAVES       both children are leaves: x = law below | law above << half the
 *                           index's bits (when every law index fits in half)
 *   EMPCC_NODE_LEAVES_WIDE  both children are leaves: x and tree[o + 2] their codes
 * In pre-order a node with a node child has one as its next node, so most nodes take two
 * entries instead of three. */
#define EMPCC_NODE_NEXT_BELOW 0u
#define EMPCC_NODE_NEXT_ABOVE 1u
#define EMPCC_NODE_LEAVES 2u
#define EMPCC_NODE_LEAVES_WIDE 3u

#endif /* EMPCC_PWA_STATUS_H */

#if (defined(EMPCC_REAL) || defined(EMPCC_Q31)) && !defined(EMPCC_PWA_TREE_H)
#define EMPCC_PWA_TREE_H

#include <stddef.h>
#include <stdint.h>

#if !defined(EMPCC_LATTICE)

/* The code of the child of the node at offset o on the side a theta <= b (below) or not. The
 * table has two entries after its last node, so o + 1 and o + 2 are read within it. */
static EMPCC_INDEX empcc_child(const EMPCC_INDEX *tree, EMPCC_INDEX n_tree, size_t o, int below)
{
    const EMPCC_INDEX w = tree[o], x = tree[o + 1];
    const unsigned half = 4 * sizeof(EMPCC_INDEX);
    if ((w & 2u) == 0) /* EMPCC_NODE_NEXT_BELOW (0): below goes to the next node; _ABOVE (1): not below */
        return below != (int)(w & 1u) ? (EMPCC_INDEX)(o + 2) : x;
    if ((w & 1u) == 0) { /* EMPCC_NODE_LEAVES */
        const EMPCC_INDEX law = below ? (EMPCC_INDEX)(x & (((EMPCC_INDEX)1 << half) - 1u)) : (EMPCC_INDEX)(x >> half);
        return (EMPCC_INDEX)(n_tree + law);
    }
    return below ? x : tree[o + 2]; /* EMPCC_NODE_LEAVES_WIDE */
}

/* The plane of the node at offset o. */
static size_t empcc_node_plane(const EMPCC_INDEX *tree, size_t o) { return (size_t)(tree[o] >> 2); }

/* The law a walk ended at: its index, or -1 with status set (EMPCC_STATUS_BAD_TABLE: the walk
 * did not end in a leaf; EMPCC_STATUS_NO_REGION: the leaf "no region"). */
static long empcc_leaf_law(EMPCC_INDEX code, EMPCC_INDEX n_tree, EMPCC_INDEX n_laws, int *status)
{
    if (code < n_tree || code - n_tree > n_laws) {
        *status |= EMPCC_STATUS_BAD_TABLE;
        return -1;
    }
    if (code - n_tree == n_laws) {
        *status |= EMPCC_STATUS_NO_REGION;
        return -1;
    }
    return (long)(code - n_tree);
}
#endif /* !EMPCC_LATTICE */

/* v clamped into [lo, hi] (any ordered type), CLAMPED added to status when it was outside. */
#define EMPCC_CLAMP(v, lo, hi, status)            \
    do {                                          \
        if ((v) < (lo)) {                         \
            (v) = (lo);                           \
            (status) |= EMPCC_STATUS_CLAMPED;     \
        } else if ((v) > (hi)) {                  \
            (v) = (hi);                           \
            (status) |= EMPCC_STATUS_CLAMPED;     \
        }                                         \
    } while (0)

/* A lattice's max over its terms k of the min over the laws l in term k of v[l] (v: each law's
 * value, of the type given), into *u: 0, or EMPCC_STATUS_BAD_TABLE when the terms' offsets or
 * law indices do not fit the tables (checked as they are read). terms: n_terms + 1 offsets,
 * then n_entries law indices. */
#define EMPCC_MAX_MIN_FUNCTION(name, type)                                                                  \
    static int name(const EMPCC_INDEX *terms, EMPCC_INDEX n_terms, EMPCC_INDEX n_entries, EMPCC_INDEX n_laws, \
                    const type *v, type *u)                                                                 \
    {                                                                                                       \
        const EMPCC_INDEX *entries = terms + (size_t)n_terms + 1;                                           \
        type best = 0, m = 0;                                                                               \
        size_t k, e;                                                                                        \
        if (n_terms == 0) return EMPCC_STATUS_BAD_TABLE;                                                    \
        for (k = 0; k < n_terms; ++k) {                                                                     \
            if (terms[k] >= terms[k + 1] || terms[k + 1] > n_entries) return EMPCC_STATUS_BAD_TABLE;        \
            for (e = terms[k]; e < terms[k + 1]; ++e) {                                                     \
                if (entries[e] >= n_laws) return EMPCC_STATUS_BAD_TABLE;                                    \
                if (e == terms[k] || v[entries[e]] < m) m = v[entries[e]];                                  \
            }                                                                                               \
            if (k == 0 || m > best) best = m;                                                               \
        }                                                                                                   \
        *u = best;                                                                                          \
        return 0;                                                                                           \
    }

#endif /* EMPCC_PWA_TREE_H */

#if defined(EMPCC_REAL) && !defined(EMPCC_PWA_H)
#define EMPCC_PWA_H

/* The NaN and Inf check (empcc_finite) and the bit-exact rounding the tables were checked
 * with need IEEE arithmetic, which these options give up. */
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "empcc_pwa.h: compile the controller without -ffast-math and -ffinite-math-only"
#endif

struct empcc_pwa {
    const EMPCC_REAL *box_lo;      /* EMPCC_N_THETA lower bounds of theta */
    const EMPCC_REAL *box_hi;      /* EMPCC_N_THETA upper bounds */
    const EMPCC_REAL *planes;      /* per plane EMPCC_N_THETA + 1 entries a, b: the test a theta <= b */
    const int16_t *plane_residues; /* float tables: per plane the rounding residues of a and b
                                      in units of residue_scale (the generator's double plane
                                      is planes + residues); NULL for double tables */
    const EMPCC_REAL *laws;        /* per law 2 EMPCC_N_THETA + 1 entries K0, u_c, c:
                                      u0 = u_c + K0 (theta - c), c a point of the law's region
                                      (no cancellation of large terms in float) */
    EMPCC_INDEX n_laws;
    /* the tree (NULL for a lattice) */
    const EMPCC_INDEX *tree;       /* the nodes in pre-order, 2 or 3 entries each (EMPCC_NODE_*),
                                      then 2 more entries (n_tree + 2 in all) */
    EMPCC_INDEX n_tree;            /* entries of tree: a code below n_tree is a node's offset,
                                      n_tree + l the leaf of law l, l = n_laws the leaf "no region" */
    EMPCC_INDEX root;              /* a node's offset, or a leaf code when the tree is one leaf */
    unsigned depth;                /* most plane tests on any path */
    /* the lattice (EMPCC_LATTICE; NULL for a tree) */
    const EMPCC_INDEX *terms;      /* n_terms + 1 offsets into the entries that follow, then the
                                      n_entries entries, law indices */
    EMPCC_INDEX n_terms, n_entries;
    EMPCC_INDEX n_planes;          /* the feasible set's facets, the planes a theta <= b */
    unsigned mirror;               /* 1 + j: the tables cover theta_j >= 0 of an odd law, u0(-theta)
                                      = -u0(theta) (bounds and u_min = -u_max symmetric); 0: none */
    EMPCC_REAL u_min, u_max;       /* every returned u0 lies in [u_min, u_max] */
    EMPCC_REAL u_safe;             /* returned where no law applies */
    EMPCC_REAL plane_tol;          /* bound on the float error of a theta - b over the box */
    EMPCC_REAL plane_err;          /* the bound at theta per unit of |a| |theta| + |b| */
    EMPCC_REAL residue_scale;      /* a power of two: a residue is plane_residues[k] * residue_scale */
};

/* x is neither NaN nor infinite (x - x is NaN for both). */
static int empcc_finite(EMPCC_REAL x) { return x == x && x - x == x - x; }

/* a theta, summed in index order. The first terms are written out: the plane test runs once
 * per tree level, and -Os would otherwise keep a loop whose control costs as much as the
 * arithmetic (the order, and so every rounding, is the loop's). */
static EMPCC_REAL empcc_dot(const EMPCC_REAL *a, const EMPCC_REAL *theta)
{
    EMPCC_REAL s = a[0] * theta[0];
    unsigned i;
#if EMPCC_N_THETA > 1
    s += a[1] * theta[1];
#endif
#if EMPCC_N_THETA > 2
    s += a[2] * theta[2];
#endif
#if EMPCC_N_THETA > 3
    s += a[3] * theta[3];
#endif
    for (i = 4; i < EMPCC_N_THETA; ++i) s += a[i] * theta[i];
    return s;
}

/* Error-free transformations (Knuth's TwoSum, Dekker's product with Veltkamp's split): the
 * exact rounding errors of a sum and of a product in EMPCC_REAL itself, so the plane tests
 * below need no wider type (no soft double on a single-precision FPU, none on an FPU-less
 * core). The volatile keeps a compiler that contracts a * b + c into a fused multiply-add
 * from folding the rounded product into the sums that need it rounded. Exact without
 * overflow and underflow: theta is clamped into the box, the planes' normals are unit
 * vectors. */
static inline EMPCC_REAL empcc_two_sum(EMPCC_REAL a, EMPCC_REAL b, EMPCC_REAL *err)
{
    const EMPCC_REAL s = a + b, v = s - a;
    *err = (a - (s - v)) + (b - v);
    return s;
}

/* Veltkamp's split: a = *hi + *lo, each with at most half the significand's bits. */
static inline void empcc_split(EMPCC_REAL a, EMPCC_REAL *hi, EMPCC_REAL *lo)
{
    volatile EMPCC_REAL scaled = (EMPCC_REAL)(sizeof(EMPCC_REAL) == sizeof(float) ? 4097.0 : 134217729.0) * a;
    const EMPCC_REAL c = scaled;
    *hi = c - (c - a);
    *lo = a - *hi;
}

static inline EMPCC_REAL empcc_two_prod(EMPCC_REAL a, EMPCC_REAL b, EMPCC_REAL *err)
{
    volatile EMPCC_REAL product = a * b;
    const EMPCC_REAL p = product;
    EMPCC_REAL ah, al, bh, bl;
#if defined(__FP_FAST_FMAF)
    if (sizeof(EMPCC_REAL) == sizeof(float)) { /* a hardware fused multiply-add (Cortex-M4F) */
        *err = (EMPCC_REAL)__builtin_fmaf((float)a, (float)b, (float)-p);
        return p;
    }
#endif
    empcc_split(a, &ah, &al);
    empcc_split(b, &bh, &bl);
    *err = ((ah * bh - p) + ah * bl + al * bh) + al * bl; /* products of halves: exact */
    return p;
}

#if !defined(__SOFTFP__)
/* a theta <= b on the generator's plane, a = h + q scale (the stored plane and its residues):
 * a theta - b as Ogita, Rump and Oishi's Dot2, the float products and sums carried error-free
 * in hi + lo, the residues' terms (2^-24 of the others) in plain float, scaled once (by a power
 * of two, exactly). Its error is ~1e-14 (|a| |theta| + |b|) plus the residues' quantisation
 * (the header states it, ~1e-11): far below the 1e-8 that the tree keeps between a plane and
 * the regions it separates. */
static int empcc_below_exactly(const EMPCC_REAL *h, const int16_t *q, EMPCC_REAL scale, const EMPCC_REAL *theta)
{
    EMPCC_REAL hi = -h[EMPCC_N_THETA], lo = 0, rq = -(EMPCC_REAL)q[EMPCC_N_THETA], ep, es;
    unsigned i;
    for (i = 0; i < EMPCC_N_THETA; ++i) {
        const EMPCC_REAL p = empcc_two_prod(h[i], theta[i], &ep);
        hi = empcc_two_sum(hi, p, &es);
        lo += es + ep;
        rq += (EMPCC_REAL)q[i] * theta[i];
    }
    return hi + (lo + rq * scale) <= 0;
}
#else
/* Without a floating-point unit (__SOFTFP__: Cortex-M0+) every operation is a libgcc call, and
 * this test in soft double (products of floats exact, the sums to 2^-53; the residues' terms in
 * float, as above) takes a third of the instructions of the error-free float one
 * (targets/README.md); both decide alike wherever theta is further than ~1e-11 from the plane,
 * and closer the tree serves theta on either side. */
static int empcc_below_exactly(const EMPCC_REAL *h, const int16_t *q, EMPCC_REAL scale, const EMPCC_REAL *theta)
{
    double d = -(double)h[EMPCC_N_THETA];
    EMPCC_REAL rq = -(EMPCC_REAL)q[EMPCC_N_THETA];
    unsigned i;
    for (i = 0; i < EMPCC_N_THETA; ++i) {
        d += (double)h[i] * (double)theta[i];
        rq += (EMPCC_REAL)q[i] * theta[i];
    }
    return d + (double)(rq * scale) <= 0;
}
#endif

/* a theta <= b for plane p. A float test can put theta within its rounding error of a plane
 * (~1e-7) on the wrong side, where neighbouring laws may differ by 1e6 N per unit of theta;
 * so a float result within the error bound (plane_tol over the box, then plane_err (|a| |theta|
 * + |b|) at theta) is redone on the stored plane (empcc_below_exactly), and theta takes the
 * side the tree was built for. */
static inline int empcc_below(const struct empcc_pwa *t, size_t p, const EMPCC_REAL *theta)
{
    const EMPCC_REAL *h = t->planes + p * (EMPCC_N_THETA + 1);
    const EMPCC_REAL s = empcc_dot(h, theta) - h[EMPCC_N_THETA];
    EMPCC_REAL m;
    unsigned i;
    if (s > t->plane_tol) return 0;
    if (s < -t->plane_tol) return 1;
    if (t->plane_residues == NULL) return s <= 0;
    /* within the bound over the box: the bound at this theta, often several times smaller */
    m = h[EMPCC_N_THETA] < 0 ? -h[EMPCC_N_THETA] : h[EMPCC_N_THETA];
    for (i = 0; i < EMPCC_N_THETA; ++i) {
        const EMPCC_REAL x = h[i] * theta[i];
        m += x < 0 ? -x : x;
    }
    m *= t->plane_err;
    if (s > m) return 0;
    if (s < -m) return 1;
    return empcc_below_exactly(h, t->plane_residues + p * (EMPCC_N_THETA + 1), t->residue_scale, theta);
}

/* u_c + K0 (theta - c) of one law row (K0, u_c, c). */
static EMPCC_REAL empcc_law(const EMPCC_REAL *law, const EMPCC_REAL *theta)
{
    const EMPCC_REAL *c = law + EMPCC_N_THETA + 1;
    EMPCC_REAL s = law[EMPCC_N_THETA] + law[0] * (theta[0] - c[0]);
    unsigned i;
#if EMPCC_N_THETA > 1 /* written out as in empcc_dot */
    s += law[1] * (theta[1] - c[1]);
#endif
#if EMPCC_N_THETA > 2
    s += law[2] * (theta[2] - c[2]);
#endif
#if EMPCC_N_THETA > 3
    s += law[3] * (theta[3] - c[3]);
#endif
    for (i = 4; i < EMPCC_N_THETA; ++i) s += law[i] * (theta[i] - c[i]);
    return s;
}

#if defined(EMPCC_LATTICE)
EMPCC_MAX_MIN_FUNCTION(empcc_max_min, EMPCC_REAL)

/* u0 at theta (in the box and the tables' half), before the force limits: 0, or the status
 * bits for which u_safe is returned instead. The lattice: theta in the feasible set (every
 * facet's test), then every law once, then the max-min over the terms. */
static int empcc_value(const struct empcc_pwa *t, const EMPCC_REAL *theta, EMPCC_REAL *u)
{
    EMPCC_REAL v[EMPCC_LATTICE];
    size_t p, l;
    for (p = 0; p < t->n_planes; ++p)
        if (!empcc_below(t, p, theta)) return EMPCC_STATUS_NO_REGION;
    if (t->n_laws > EMPCC_LATTICE) return EMPCC_STATUS_BAD_TABLE;
    for (l = 0; l < t->n_laws; ++l) v[l] = empcc_law(t->laws + l * (2 * EMPCC_N_THETA + 1), theta);
    return empcc_max_min(t->terms, t->n_terms, t->n_entries, t->n_laws, v, u);
}
#else
/* u0 at theta as above. The tree: the walk to a leaf, then its law. */
static int empcc_value(const struct empcc_pwa *t, const EMPCC_REAL *theta, EMPCC_REAL *u)
{
    EMPCC_INDEX code = t->root;
    unsigned step;
    long l;
    int status = 0;
    for (step = 0; step < t->depth && code < t->n_tree; ++step)
        code = empcc_child(t->tree, t->n_tree, code, empcc_below(t, empcc_node_plane(t->tree, code), theta));
    l = empcc_leaf_law(code, t->n_tree, t->n_laws, &status);
    if (l < 0) return status;
    *u = empcc_law(t->laws + (size_t)l * (2 * EMPCC_N_THETA + 1), theta);
    return 0;
}
#endif

static int empcc_pwa_eval(const struct empcc_pwa *t, const EMPCC_REAL theta_in[], EMPCC_REAL *u0)
{
    EMPCC_REAL theta[EMPCC_N_THETA];
    EMPCC_REAL u = 0;
    unsigned i;
    int status = EMPCC_STATUS_OK, mirrored = 0, located;

    for (i = 0; i < EMPCC_N_THETA; ++i) {
        EMPCC_REAL x = theta_in[i];
        if (!empcc_finite(x)) {
            *u0 = t->u_safe;
            return EMPCC_STATUS_NONFINITE;
        }
        EMPCC_CLAMP(x, t->box_lo[i], t->box_hi[i], status);
        theta[i] = x;
    }
    if (t->mirror != 0 && theta[t->mirror - 1] < 0) { /* negation is exact */
        mirrored = 1;
        for (i = 0; i < EMPCC_N_THETA; ++i) theta[i] = -theta[i];
    }
    located = empcc_value(t, theta, &u);
    if (located != 0) {
        *u0 = t->u_safe;
        return status | located;
    }
    if (u != u) u = t->u_safe; /* inf - inf in the sum: cannot happen with finite tables */
    else if (u < t->u_min) u = t->u_min;
    else if (u > t->u_max) u = t->u_max;
    *u0 = mirrored ? -u : u;
    return status;
}

#endif /* EMPCC_REAL, EMPCC_PWA_H */

#if defined(EMPCC_Q31) && !defined(EMPCC_PWA_Q31_H)
#define EMPCC_PWA_Q31_H

/* Fixed point, for cores without an FPU: integers only, no libgcc call. theta_i is x_i 2^-f_i
 * and u0 is y 2^-g (the generator's formats, stated in the header) with |x_i| < 2^29, so every
 * difference x_i - c_i fits 30 bits. Signed 64-bit sums are formed in uint64_t, modulo 2^64
 * (their true values are far below 2^63), and no negative number is shifted right: C leaves
 * that to the implementation. */
struct empcc_pwa_q31 {
    const int32_t *box_lo, *box_hi; /* EMPCC_N_THETA bounds of x, the box rounded inwards */
    const int16_t *planes;          /* per plane EMPCC_N_THETA pairs hi, lo: A_i = hi 2^16 + lo,
                                       lo in [-2^15, 2^15), A the plane scaled by a power of two
                                       2^E of its own, rounded (sum |A_i| <= 2^29) */
    const int64_t *plane_b;         /* per plane B, its offset b rounded likewise */
    const int16_t *plane_residues;  /* per plane EMPCC_N_THETA + 1: the next 16 bits of A and B,
                                       2^16 (alpha 2^E - A) rounded, then B's */
    const int32_t *laws;            /* per law 2 EMPCC_N_THETA + 2 entries K, c, y_c, s:
                                       y = y_c + round(K (x - c) 2^-s), 0 <= s <= 62 */
    EMPCC_INDEX n_laws;
    const EMPCC_INDEX *tree;        /* the tree or the lattice, as struct empcc_pwa's */
    EMPCC_INDEX n_tree, root;
    unsigned depth;
    const EMPCC_INDEX *terms;
    EMPCC_INDEX n_terms, n_entries, n_planes;
    unsigned mirror;                /* as struct empcc_pwa's */
    int32_t u_min, u_max, u_safe;   /* in units of 2^-g, u_min and u_max rounded inwards */
};

/* x = hi 2^16 + lo with lo in [-2^15, 2^15) (|x| < 2^31 - 2^15). */
static void empcc_halves(int32_t x, int32_t *hi, int32_t *lo)
{
    const uint32_t u = (uint32_t)x;
    const int32_t l = (int32_t)((u & 0xFFFFu) ^ 0x8000u) - 0x8000;
    *lo = l;
    *hi = (int32_t)(((u - (uint32_t)l) >> 16) ^ 0x8000u) - 0x8000;
}

/* a x exactly (|a|, |x| <= 2^30) from four 16 x 16-bit products: ARMv6-M multiplies 32 x 32 ->
 * 32 bits only, and libgcc's 64-bit multiply costs three times as much. x given as its halves. */
static uint64_t empcc_mul(int32_t a, int32_t xh, int32_t xl)
{
    int32_t ah, al;
    empcc_halves(a, &ah, &al);
    return ((uint64_t)(int64_t)(ah * xh) << 32) + ((uint64_t)((int64_t)(ah * xl) + (int64_t)(al * xh)) << 16) +
           (uint64_t)(int64_t)(al * xl);
}

/* v as the signed number it is modulo 2^64 (|v| < 2^63). */
static int64_t empcc_signed(uint64_t v)
{
    return v >> 63 ? -(int64_t)(~v) - 1 : (int64_t)v;
}

/* The halves of x (empcc_halves) and the bound of the plane tests' first stage at x:
 * ceil((sum |x_i| + 1) / 2) for the rounding of A and B, plus 2^15 sum |xl_i| for the products
 * of the low halves that stage leaves out (empcc_q31_below). */
static uint64_t empcc_q31_prepare(const int32_t *x, int32_t *xh, int32_t *xl)
{
    uint64_t half = 2, low = 0;
    unsigned i;
    for (i = 0; i < EMPCC_N_THETA; ++i) {
        empcc_halves(x[i], &xh[i], &xl[i]);
        half += (uint32_t)(x[i] < 0 ? -x[i] : x[i]);
        low += (uint32_t)(xl[i] < 0 ? -xl[i] : xl[i]);
    }
    return (half >> 1) + (low << 15);
}

/* The second stage of empcc_q31_below, for s = the first stage's A x - B within its bound:
 * s + sum al xl = A x - B exactly, |A x - B| <= 2 bound < 2^35, and the residues carry A and B
 * 16 bits further: the sign of (A x - B) 2^16 + R x - R_b, within 2^-15 bound of the exact
 * value, decides. The residues' high products sum in 32 bits as the middle ones do (|r_i| <=
 * 2^15). Kept out of line (GCC), so that the first stage keeps its registers. */
#if defined(__GNUC__)
__attribute__((noinline))
#endif
static int empcc_q31_below_exactly(const int16_t *a, const int16_t *r, uint64_t s, const int32_t *xh, const int32_t *xl)
{
    int32_t rh = 0;
    int64_t fine = 0;
    unsigned i;
    for (i = 0; i < EMPCC_N_THETA; ++i) {
        s += (uint64_t)(int64_t)(a[2 * i + 1] * xl[i]);
        rh += r[i] * xh[i];
        fine += r[i] * xl[i];
    }
    return (empcc_signed(s) + rh) * 65536 + fine - r[EMPCC_N_THETA] <= 0;
}

/* A x <= B on the generator's plane, x given as halves, bound from empcc_q31_prepare. A and B
 * are alpha 2^E and beta 2^E (the double plane scaled) rounded, each within 1/2. The first
 * stage forms A x - B in 32-bit sums, 2^32 sum ah xh + 2^16 sum (ah xl + al xh) - B, which
 * leaves out sum al xl: within bound of (alpha x - beta) 2^E, so beyond it the sign decides.
 * (The generator's formats keep |sum ah xh| < 2^27 and |sum (ah xl + al xh)| < 2^31.) Within
 * it (theta within ~2^-27 of the plane, relative) the second stage decides. */
static int empcc_q31_below(const struct empcc_pwa_q31 *t, size_t p, const int32_t *xh, const int32_t *xl, uint64_t bound)
{
    const int16_t *a = t->planes + p * 2 * EMPCC_N_THETA;
    int32_t h = a[0] * xh[0], m = a[0] * xl[0] + a[1] * xh[0];
    uint64_t s;
    unsigned i;
#if EMPCC_N_THETA > 1 /* the first terms written out, as in empcc_dot */
    h += a[2] * xh[1];
    m += a[2] * xl[1] + a[3] * xh[1];
#endif
#if EMPCC_N_THETA > 2
    h += a[4] * xh[2];
    m += a[4] * xl[2] + a[5] * xh[2];
#endif
#if EMPCC_N_THETA > 3
    h += a[6] * xh[3];
    m += a[6] * xl[3] + a[7] * xh[3];
#endif
    for (i = 4; i < EMPCC_N_THETA; ++i) {
        h += a[2 * i] * xh[i];
        m += a[2 * i] * xl[i] + a[2 * i + 1] * xh[i];
    }
    s = ((uint64_t)(uint32_t)h << 32) + ((uint64_t)(int64_t)m << 16) - (uint64_t)t->plane_b[p];
    if (s + bound > 2 * bound) return (int)(s >> 63); /* |s| > bound: its sign */
    return empcc_q31_below_exactly(a, t->plane_residues + p * (EMPCC_N_THETA + 1), s, xh, xl);
}

/* v 2^-s rounded down, 0 <= s < 64, in 32-bit shifts (a 64-bit shift by a variable amount is a
 * libgcc call on ARMv6-M). */
static uint64_t empcc_shr(uint64_t v, unsigned s)
{
    const uint32_t hi = (uint32_t)(v >> 32), lo = (uint32_t)v;
    if (s >= 32) return hi >> (s - 32);
    if (s == 0) return v;
    return (uint64_t)(hi >> s) << 32 | (lo >> s | hi << (32 - s));
}

/* y_c + round(K (x - c) 2^-s), half up, clamped into [u_min, u_max]. |K| sums to at most
 * 2^30 + 2 and |x - c| < 2^30, so |K (x - c)| < 2^61: biased by 2^62 the sum is positive, and
 * its shifts round down. */
static int32_t empcc_q31_law(const struct empcc_pwa_q31 *t, const int32_t *law, const int32_t *x)
{
    const int32_t *c = law + EMPCC_N_THETA;
    const unsigned shift = (unsigned)law[2 * EMPCC_N_THETA + 1];
    uint64_t s = (uint64_t)1 << 62;
    int64_t y;
    unsigned i;
    for (i = 0; i < EMPCC_N_THETA; ++i) {
        int32_t dh, dl;
        empcc_halves(x[i] - c[i], &dh, &dl);
        s += empcc_mul(law[i], dh, dl);
    }
    if (shift > 0) s = (empcc_shr(s, shift - 1) + 1) >> 1; /* floor((s + 2^(shift-1)) 2^-shift) */
    y = (int64_t)law[2 * EMPCC_N_THETA] + ((int64_t)s - (int64_t)empcc_shr((uint64_t)1 << 62, shift));
    return y < t->u_min ? t->u_min : y > t->u_max ? t->u_max : (int32_t)y;
}

#if defined(EMPCC_LATTICE)
EMPCC_MAX_MIN_FUNCTION(empcc_q31_max_min, int32_t)

/* As empcc_value: the feasible set's facets, then every law (each clamped into [u_min, u_max]:
 * the clamp is monotone, so it commutes with max and min), then the max-min. */
static int empcc_q31_value(const struct empcc_pwa_q31 *t, const int32_t *x, int32_t *u)
{
    int32_t xh[EMPCC_N_THETA], xl[EMPCC_N_THETA], v[EMPCC_LATTICE];
    const uint64_t bound = empcc_q31_prepare(x, xh, xl);
    size_t p, l;
    for (p = 0; p < t->n_planes; ++p)
        if (!empcc_q31_below(t, p, xh, xl, bound)) return EMPCC_STATUS_NO_REGION;
    if (t->n_laws > EMPCC_LATTICE) return EMPCC_STATUS_BAD_TABLE;
    for (l = 0; l < t->n_laws; ++l) v[l] = empcc_q31_law(t, t->laws + l * (2 * EMPCC_N_THETA + 2), x);
    return empcc_q31_max_min(t->terms, t->n_terms, t->n_entries, t->n_laws, v, u);
}
#else
/* As empcc_value: the walk to a leaf, then its law. */
static int empcc_q31_value(const struct empcc_pwa_q31 *t, const int32_t *x, int32_t *u)
{
    int32_t xh[EMPCC_N_THETA], xl[EMPCC_N_THETA];
    const uint64_t bound = empcc_q31_prepare(x, xh, xl);
    EMPCC_INDEX code = t->root;
    unsigned step;
    long l;
    int status = 0;
    for (step = 0; step < t->depth && code < t->n_tree; ++step)
        code = empcc_child(t->tree, t->n_tree, code, empcc_q31_below(t, empcc_node_plane(t->tree, code), xh, xl, bound));
    l = empcc_leaf_law(code, t->n_tree, t->n_laws, &status);
    if (l < 0) return status;
    *u = empcc_q31_law(t, t->laws + (size_t)l * (2 * EMPCC_N_THETA + 2), x);
    return 0;
}
#endif

static int empcc_pwa_q31_eval(const struct empcc_pwa_q31 *t, const int32_t x_in[], int32_t *u0)
{
    int32_t x[EMPCC_N_THETA], u = 0;
    unsigned i;
    int status = EMPCC_STATUS_OK, mirrored = 0, located;

    for (i = 0; i < EMPCC_N_THETA; ++i) {
        int32_t v = x_in[i];
        EMPCC_CLAMP(v, t->box_lo[i], t->box_hi[i], status);
        x[i] = v;
    }
    if (t->mirror != 0 && x[t->mirror - 1] < 0) { /* exact: the box is symmetric */
        mirrored = 1;
        for (i = 0; i < EMPCC_N_THETA; ++i) x[i] = -x[i];
    }
    located = empcc_q31_value(t, x, &u);
    if (located != 0) {
        *u0 = t->u_safe;
        return status | located;
    }
    *u0 = mirrored ? -u : u; /* exact: u_min = -u_max */
    return status;
}

#endif /* EMPCC_Q31, EMPCC_PWA_Q31_H */
