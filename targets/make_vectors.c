/* make_vectors.c: writes the test vectors of the firmware test (a C header): theta, and the u0
 * and status that fw_mpc_eval returns for it on the host, plus its tree depth. Compiled with the
 * host C compiler from the same generated sources as the firmware.
 *
 *   make_vectors OUT.h
 *
 * The vectors: points on the deepest tree paths (the worst case per call), the box corners,
 * points outside the box, NaN and Inf, and uniform random points in the box. Theta and u0 are
 * written as IEEE single bit patterns, so they reach the target exactly. For q31 tables
 * (FW_MPC_U_FRAC_BITS defined) they are the int32_t values themselves, and there is no NaN. */
#include <glpk.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The controller itself, included rather than linked: the path search reads its static tables. */
#include "fw_mpc.c"

#define N FW_MPC_N_THETA
#define N_VECTORS 1000
#define N_DEEP 100       /* points on the deepest paths */
#define N_CORNERS 16     /* 2^N corners of the box, and as many at twice the corner (clamped) */
#define N_OUTSIDE 32     /* random outside the box, each coordinate in twice the box */
#define MAX_DEPTH 64
#define SEED 0x5eed2024u

enum { RANDOM, DEEP, CORNER, OUTSIDE, NONFINITE, N_KINDS };
static const char *const kind_name[N_KINDS] = {"random", "deepest", "corner", "outside", "nonfinite"};

#ifdef FW_MPC_U_FRAC_BITS
#define Q31 1
static const struct empcc_pwa_q31 *const T = &fw_tables;
static const int frac[N] = {FW_MPC_THETA_FRAC_BITS_LIST};
#else
#define Q31 0
static const struct empcc_pwa *const T = &fw_tables;
#endif
typedef fw_real_t value;

/* theta_i as a double, and back (rounded to nearest, saturated to the int32_t range for q31). */
static double real_of(unsigned i, value v)
{
#if Q31
    return ldexp((double)v, -frac[i]);
#else
    (void)i;
    return v;
#endif
}

static value value_of(unsigned i, double x)
{
#if Q31
    const double r = floor(ldexp(x, frac[i]) + 0.5);
    return r >= 2147483647.0 ? INT32_MAX : r <= -2147483648.0 ? INT32_MIN : (value)r;
#else
    (void)i;
    return (value)x;
#endif
}

struct vector {
    value theta[N];
    int kind;
};
static struct vector vectors[N_VECTORS];
static unsigned n_vectors;

static void add(const value theta[N], int kind)
{
    memcpy(vectors[n_vectors].theta, theta, sizeof vectors[0].theta);
    vectors[n_vectors++].kind = kind;
}

static unsigned long long rng_state = SEED;

/* splitmix64: a fixed sequence on every host, unlike rand(). */
static double uniform(double lo, double hi)
{
    unsigned long long z = (rng_state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    z ^= z >> 31;
    return lo + (hi - lo) * (double)(z >> 11) * (1.0 / 9007199254740992.0);
}

static void random_in_box(value theta[N])
{
    unsigned i;
    for (i = 0; i < N; ++i) theta[i] = value_of(i, uniform(real_of(i, T->box_lo[i]), real_of(i, T->box_hi[i])));
}

/* Plane tests fw_mpc_eval makes at theta (0 when non-finite): the runtime's clamp and walk, with
 * its plane test. *last and *side: the last node tested and the branch taken there. */
static int below(EMPCC_INDEX node, const value theta[N])
{
#if Q31
    int32_t xh[N], xl[N];
    const uint64_t bound = empcc_q31_prepare(theta, xh, xl);
    return empcc_q31_below(T, empcc_node_plane(T->tree, node), xh, xl, bound);
#else
    return empcc_below(T, empcc_node_plane(T->tree, node), theta);
#endif
}

static unsigned walk(const value theta_in[N], long *last, int *side)
{
    value theta[N];
    EMPCC_INDEX code = T->root;
    unsigned i, step;
    int clamped = 0;
    *last = -1;
    *side = 0;
    for (i = 0; i < N; ++i) {
        value x = theta_in[i];
#if !Q31
        if (!empcc_finite(x)) return 0;
#endif
        EMPCC_CLAMP(x, T->box_lo[i], T->box_hi[i], clamped);
        theta[i] = x;
    }
    for (step = 0; step < T->depth && code < T->n_tree; ++step) {
        *side = below(code, theta) ? 0 : 1;
        *last = (long)code;
        code = empcc_child(T->tree, T->n_tree, code, !*side);
    }
    return step;
}

/* The cell of a leaf: the box, then the tests on its path, each as a theta <= b. */
struct halfspace {
    double a[N], b;
};
static struct halfspace cell[2 * N + MAX_DEPTH];

/* The centre of the largest ball in the first n halfspaces of cell (an LP in theta and the
 * radius r: a theta + |a| r <= b); 0 if the cell has no interior. */
static int chebyshev_centre(unsigned n, value out[N])
{
    static int ia[1 + (2 * N + MAX_DEPTH) * (N + 1)], ja[1 + (2 * N + MAX_DEPTH) * (N + 1)];
    static double ar[1 + (2 * N + MAX_DEPTH) * (N + 1)];
    glp_prob *lp = glp_create_prob();
    int ne = 0, found;
    unsigned i, k;
    glp_term_out(GLP_OFF);
    glp_set_obj_dir(lp, GLP_MAX);
    glp_add_rows(lp, (int)n);
    glp_add_cols(lp, N + 1);
    for (i = 1; i <= N; ++i) glp_set_col_bnds(lp, (int)i, GLP_FR, 0, 0);
    glp_set_col_bnds(lp, N + 1, GLP_DB, 0, 1);
    glp_set_obj_coef(lp, N + 1, 1);
    for (k = 0; k < n; ++k) {
        double aa = 0;
        for (i = 0; i < N; ++i) {
            aa += cell[k].a[i] * cell[k].a[i];
            ++ne;
            ia[ne] = (int)k + 1;
            ja[ne] = (int)i + 1;
            ar[ne] = cell[k].a[i];
        }
        ++ne;
        ia[ne] = (int)k + 1;
        ja[ne] = N + 1;
        ar[ne] = sqrt(aa);
        glp_set_row_bnds(lp, (int)k + 1, GLP_UP, 0, cell[k].b);
    }
    glp_load_matrix(lp, ne, ia, ja, ar);
    found = glp_simplex(lp, NULL) == 0 && glp_get_status(lp) == GLP_OPT && glp_get_obj_val(lp) > 0;
    for (i = 0; i < N; ++i) out[i] = value_of(i, glp_get_col_prim(lp, (int)i + 1));
    glp_delete_prob(lp);
    return found;
}

static unsigned leaves_at[MAX_DEPTH + 1], found_at[MAX_DEPTH + 1];
static unsigned search_from = MAX_DEPTH + 1; /* leaves this deep get a point */
static struct found {
    value theta[N];
    unsigned depth;
} *deep; /* the points found */
static unsigned n_deep;

/* A point of the leaf below node (branch side) at depth, kept if the float walk reaches it. */
static void search_leaf(EMPCC_INDEX node, int side, unsigned depth)
{
    value theta[N];
    long last;
    int last_side;
    if (chebyshev_centre(2 * N + depth, theta) && walk(theta, &last, &last_side) == depth &&
        last == (long)node && last_side == side) {
        memcpy(deep[n_deep].theta, theta, sizeof theta);
        deep[n_deep++].depth = depth;
        ++found_at[depth];
    }
}

static void visit(EMPCC_INDEX node, unsigned depth)
{
    const size_t p = empcc_node_plane(T->tree, node);
    double a[N], b, norm = 0;
    int side;
    unsigned i;
#if Q31 /* A x <= B, x_i = theta_i 2^f_i */
    for (i = 0; i < N; ++i) a[i] = ldexp(65536.0 * T->planes[2 * (p * N + i)] + T->planes[2 * (p * N + i) + 1], frac[i]);
    b = (double)T->plane_b[p];
#else
    for (i = 0; i < N; ++i) a[i] = T->planes[p * (N + 1) + i];
    b = T->planes[p * (N + 1) + N];
#endif
    for (i = 0; i < N; ++i) norm += a[i] * a[i];
    norm = sqrt(norm);
    for (side = 0; side < 2; ++side) {
        struct halfspace *c = &cell[2 * N + depth];
        EMPCC_INDEX child = empcc_child(T->tree, T->n_tree, node, !side);
        for (i = 0; i < N; ++i) c->a[i] = (side ? -a[i] : a[i]) / norm;
        c->b = (side ? -b : b) / norm;
        if (child < T->n_tree) {
            visit(child, depth + 1);
        } else {
            ++leaves_at[depth + 1];
            if (depth + 1 >= search_from) search_leaf(node, side, depth + 1);
        }
    }
}

static unsigned bits(value x)
{
    unsigned u;
    memcpy(&u, &x, sizeof u);
    return u;
}

#if !Q31
static float from_bits(unsigned u)
{
    float x;
    memcpy(&x, &u, sizeof x);
    return x;
}
#endif

int main(int argc, char **argv)
{
    unsigned i, j, d, n_leaves = 0, n_kind[N_KINDS] = {0};
    value theta[N];
    FILE *out;

    if (argc != 2) {
        fprintf(stderr, "usage: %s OUT.h\n", argv[0]);
        return 1;
    }
    if (T->root >= T->n_tree || T->depth > MAX_DEPTH) {
        fprintf(stderr, "make_vectors: a tree of one leaf or deeper than %d\n", MAX_DEPTH);
        return 1;
    }

    /* Count the leaves per depth, then search a point on every leaf of the deepest levels that
     * hold at least N_DEEP leaves. */
    for (i = 0; i < 2 * N; ++i) { /* the box: theta_k <= hi_k, -theta_k <= -lo_k */
        memset(&cell[i], 0, sizeof cell[i]);
        cell[i].a[i / 2] = i % 2 ? -1.0 : 1.0;
        cell[i].b = i % 2 ? -real_of(i / 2, T->box_lo[i / 2]) : real_of(i / 2, T->box_hi[i / 2]);
    }
    visit(T->root, 0);
    for (d = MAX_DEPTH; d > 0 && n_leaves < N_DEEP; --d) n_leaves += leaves_at[d];
    search_from = d + 1;
    deep = malloc(n_leaves * sizeof *deep);
    if (!deep) return 1;
    memset(leaves_at, 0, sizeof leaves_at);
    visit(T->root, 0);

    for (d = T->depth, j = 0; d >= search_from; --d) { /* deepest first, then in tree order */
        for (i = 0; i < n_deep && j < N_DEEP; ++i) {
            if (deep[i].depth != d) continue;
            add(deep[i].theta, DEEP);
            ++j;
        }
    }
    for (i = 0; i < N_CORNERS; ++i) {
        for (j = 0; j < N; ++j) theta[j] = (i >> j) & 1 ? T->box_hi[j] : T->box_lo[j];
        add(theta, CORNER);
        for (j = 0; j < N; ++j) theta[j] *= 2;
        add(theta, OUTSIDE);
    }
    for (i = 0; i < N_OUTSIDE; ++i) {
        int outside = 0;
        while (!outside) {
            for (j = 0; j < N; ++j) {
                theta[j] = value_of(j, uniform(2.0 * real_of(j, T->box_lo[j]), 2.0 * real_of(j, T->box_hi[j])));
                outside |= theta[j] < T->box_lo[j] || theta[j] > T->box_hi[j];
            }
        }
        add(theta, OUTSIDE);
    }
#if !Q31
    for (i = 0; i < N; ++i) {
        static const unsigned nonfinite[] = {0x7fc00000u, 0x7f800000u, 0xff800000u}; /* NaN, +-Inf */
        for (j = 0; j < sizeof nonfinite / sizeof nonfinite[0]; ++j) {
            random_in_box(theta); /* and one coordinate NaN or infinite */
            theta[i] = from_bits(nonfinite[j]);
            add(theta, NONFINITE);
        }
    }
    random_in_box(theta);
    theta[N - 1] = from_bits(0xffc00001u); /* a negative NaN with a payload */
    add(theta, NONFINITE);
#endif
    while (n_vectors < N_VECTORS) {
        random_in_box(theta);
        add(theta, RANDOM);
    }

    out = fopen(argv[1], "w");
    if (!out) {
        perror(argv[1]);
        return 1;
    }
    for (i = 0; i < n_vectors; ++i) ++n_kind[vectors[i].kind];
    fprintf(out, "/* fw_vectors.h: test vectors of fw_mpc_eval, written by targets/make_vectors.c "
                 "(do not edit).\n * Expected u0 and status computed on the host; theta and u0 as "
                 "%s.\n *\n * Vectors:", Q31 ? "int32_t values (q31)" : "IEEE single bit patterns");
    for (i = 0; i < N_KINDS; ++i) fprintf(out, " %u %s%s", n_kind[i], kind_name[i], i + 1 < N_KINDS ? "," : "");
    fprintf(out, " (random: uniform in the box, seed 0x%x).\n * Tree of %u table entries, depth %u. "
                 "Leaves per depth, deepest first (points found on them / leaves):\n *  ",
            SEED, (unsigned)T->n_tree, T->depth);
    for (d = T->depth; d >= search_from; --d) fprintf(out, " depth %u: %u/%u", d, found_at[d], leaves_at[d]);
    fprintf(out, "\n * The %u deepest found are the \"deepest\" vectors. */\n", n_kind[DEEP]);
    fprintf(out, "#ifndef FW_VECTORS_H\n#define FW_VECTORS_H\n\n#include <stdint.h>\n\n"
                 "#define FW_VEC_N %u\n#define FW_VEC_TREE_DEPTH %u\n",
            n_vectors, T->depth);
    fprintf(out, "\nstatic const char *const fw_vec_kind_name[%d] = {", N_KINDS);
    for (i = 0; i < N_KINDS; ++i) fprintf(out, "\"%s\"%s", kind_name[i], i + 1 < N_KINDS ? ", " : "};\n\n");
    fprintf(out, "struct fw_vector {\n    uint32_t theta[%d]; /* bit patterns */\n"
                 "    uint32_t u0;       /* bit pattern of the host's u0 */\n"
                 "    uint8_t status;    /* the host's status */\n"
                 "    uint8_t depth;     /* plane tests on its tree path */\n"
                 "    uint8_t kind;      /* index into fw_vec_kind_name */\n};\n\n"
                 "static const struct fw_vector fw_vectors[FW_VEC_N] = {\n",
            N);
    for (i = 0; i < n_vectors; ++i) {
        value u0;
        int status = fw_mpc_eval(vectors[i].theta, &u0);
        long last;
        int side;
        fprintf(out, "    {{");
        for (j = 0; j < N; ++j) fprintf(out, "0x%08xu%s", bits(vectors[i].theta[j]), j + 1 < N ? ", " : "");
        fprintf(out, "}, 0x%08xu, %d, %u, %d},\n", bits(u0), status, walk(vectors[i].theta, &last, &side),
                vectors[i].kind);
    }
    fprintf(out, "};\n\n#endif\n");
    return fclose(out) != 0;
}
