/*
 * empcc runtime: evaluates an explicit MPC first-move law stored as a point-location tree
 * (hand-written C99, valid C++; the generated controller supplies the tables).
 *
 * Two parts, guarded separately:
 *   the status bits, always: the one definition of them (a generated <prefix>_mpc.h includes
 *     this file for them and names them <PREFIX>_MPC_*; empcc's C++ side reads them here too);
 *   the evaluator, only where EMPCC_REAL is defined: a generated <prefix>_mpc.c defines
 *     EMPCC_REAL     its real type (float or double),
 *     EMPCC_INDEX    an unsigned integer type wide enough for every node and leaf code,
 *     EMPCC_N_THETA  the number of parameters,
 *   and includes it again.
 * Everything here is static, so several controllers can share one program. No malloc, no
 * libc, no recursion; the tree walk is bounded by the stored depth.
 */
#ifndef EMPCC_PWA_STATUS_H
#define EMPCC_PWA_STATUS_H

/* Status bits returned by the evaluation. */
#define EMPCC_STATUS_OK 0          /* theta inside the box, u0 from the law of its region */
#define EMPCC_STATUS_CLAMPED 1     /* theta was outside the box and clamped into it */
#define EMPCC_STATUS_NO_REGION 2   /* theta outside the feasible set: u0 = u_safe */
#define EMPCC_STATUS_NONFINITE 4   /* NaN or Inf in theta: u0 = u_safe */
#define EMPCC_STATUS_BAD_TABLE 8   /* the walk did not end in a leaf (corrupted tables): u0 = u_safe */

#endif /* EMPCC_PWA_STATUS_H */

#if defined(EMPCC_REAL) && !defined(EMPCC_PWA_H)
#define EMPCC_PWA_H

/* The NaN and Inf check (empcc_finite) and the bit-exact rounding the tables were checked
 * with need IEEE arithmetic, which these options give up. */
#if defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)
#error "empcc_pwa.h: compile the controller without -ffast-math and -ffinite-math-only"
#endif

#include <stddef.h>

struct empcc_pwa {
    const EMPCC_REAL *box_lo;      /* EMPCC_N_THETA lower bounds of theta */
    const EMPCC_REAL *box_hi;      /* EMPCC_N_THETA upper bounds */
    const EMPCC_REAL *planes;      /* per plane EMPCC_N_THETA + 1 entries a, b: the test a theta <= b */
    const EMPCC_REAL *plane_residues; /* float tables: per plane the rounding residues of a and b
                                         (the generator's double plane is planes + residues);
                                         NULL for double tables */
    const EMPCC_INDEX *node_plane; /* per node: its plane */
    const EMPCC_INDEX *node_child; /* per node: children for a theta <= b and > b; a code below
                                      n_nodes is a node, n_nodes + l is the leaf of law l, and
                                      l = n_laws the leaf "no region" */
    const EMPCC_REAL *laws;        /* per law 2 EMPCC_N_THETA + 1 entries K0, u_c, c:
                                      u0 = u_c + K0 (theta - c), c a point of the law's region
                                      (no cancellation of large terms in float) */
    EMPCC_INDEX n_nodes;
    EMPCC_INDEX n_laws;
    EMPCC_INDEX root;              /* a node, or a leaf code when the tree is one leaf */
    unsigned depth;                /* most plane tests on any path */
    unsigned mirror;               /* 1 + j: the tree covers theta_j >= 0 of an odd law, u0(-theta)
                                      = -u0(theta) (bounds and u_min = -u_max symmetric); 0: none */
    EMPCC_REAL u_min, u_max;       /* every returned u0 lies in [u_min, u_max] */
    EMPCC_REAL u_safe;             /* returned where no law applies */
    EMPCC_REAL plane_tol;          /* bound on the float error of a theta - b over the box */
};

/* x is neither NaN nor infinite (x - x is NaN for both). */
static int empcc_finite(EMPCC_REAL x) { return x == x && x - x == x - x; }

static EMPCC_REAL empcc_dot(const EMPCC_REAL *a, const EMPCC_REAL *theta)
{
    EMPCC_REAL s = a[0] * theta[0];
    unsigned i;
    for (i = 1; i < EMPCC_N_THETA; ++i) s += a[i] * theta[i];
    return s;
}

/* a theta <= b for plane p. A float test can put theta within its rounding error of a plane
 * (~1e-7) on the wrong side, where neighbouring laws may differ by 1e6 N per unit of theta;
 * so a float result within plane_tol of b is redone in double on the generator's plane: the
 * products of floats are exact there, and theta takes the side the tree was built for. */
static inline int empcc_below(const struct empcc_pwa *t, size_t p, const EMPCC_REAL *theta)
{
    const EMPCC_REAL *h = t->planes + p * (EMPCC_N_THETA + 1);
    const EMPCC_REAL s = empcc_dot(h, theta) - h[EMPCC_N_THETA];
    const EMPCC_REAL *r;
    double d = 0;
    unsigned i;
    if (s > t->plane_tol) return 0;
    if (s < -t->plane_tol || t->plane_residues == NULL) return s <= 0;
    r = t->plane_residues + p * (EMPCC_N_THETA + 1);
    for (i = 0; i < EMPCC_N_THETA; ++i) d += ((double)h[i] + (double)r[i]) * (double)theta[i];
    return d <= (double)h[EMPCC_N_THETA] + (double)r[EMPCC_N_THETA];
}

/* u_c + K0 (theta - c) of one law row (K0, u_c, c). */
static EMPCC_REAL empcc_law(const EMPCC_REAL *law, const EMPCC_REAL *theta)
{
    const EMPCC_REAL *c = law + EMPCC_N_THETA + 1;
    EMPCC_REAL s = law[EMPCC_N_THETA];
    unsigned i;
    for (i = 0; i < EMPCC_N_THETA; ++i) s += law[i] * (theta[i] - c[i]);
    return s;
}

static int empcc_pwa_eval(const struct empcc_pwa *t, const EMPCC_REAL theta_in[], EMPCC_REAL *u0)
{
    EMPCC_REAL theta[EMPCC_N_THETA];
    EMPCC_INDEX code = t->root;
    const EMPCC_REAL *law;
    EMPCC_REAL u;
    unsigned i, step;
    int status = EMPCC_STATUS_OK, mirrored = 0;

    for (i = 0; i < EMPCC_N_THETA; ++i) {
        EMPCC_REAL x = theta_in[i];
        if (!empcc_finite(x)) {
            *u0 = t->u_safe;
            return EMPCC_STATUS_NONFINITE;
        }
        if (x < t->box_lo[i]) {
            x = t->box_lo[i];
            status |= EMPCC_STATUS_CLAMPED;
        } else if (x > t->box_hi[i]) {
            x = t->box_hi[i];
            status |= EMPCC_STATUS_CLAMPED;
        }
        theta[i] = x;
    }
    if (t->mirror != 0 && theta[t->mirror - 1] < 0) { /* negation is exact */
        mirrored = 1;
        for (i = 0; i < EMPCC_N_THETA; ++i) theta[i] = -theta[i];
    }
    for (step = 0; step < t->depth && code < t->n_nodes; ++step)
        code = t->node_child[2 * (size_t)code + (empcc_below(t, t->node_plane[code], theta) ? 0 : 1)];
    if (code < t->n_nodes || code - t->n_nodes > t->n_laws) {
        *u0 = t->u_safe;
        return status | EMPCC_STATUS_BAD_TABLE;
    }
    code = (EMPCC_INDEX)(code - t->n_nodes);
    if (code == t->n_laws) {
        *u0 = t->u_safe;
        return status | EMPCC_STATUS_NO_REGION;
    }
    law = t->laws + (size_t)code * (2 * EMPCC_N_THETA + 1);
    u = empcc_law(law, theta);
    if (u != u) u = t->u_safe; /* inf - inf in the sum: cannot happen with finite tables */
    else if (u < t->u_min) u = t->u_min;
    else if (u > t->u_max) u = t->u_max;
    *u0 = mirrored ? -u : u;
    return status;
}

#endif /* EMPCC_REAL, EMPCC_PWA_H */
