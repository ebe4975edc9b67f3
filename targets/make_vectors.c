/* make_vectors.c: writes the test vectors of the firmware test (a C header): theta, and the u0
 * and status that fw_mpc_eval returns for it on the host, plus its tree depth. Compiled with the
 * host C compiler from the same generated sources as the firmware.
 *
 *   make_vectors OUT.h
 *
 * The vectors: points on the deepest tree paths (the worst case per call), the box corners,
 * points outside the box, NaN and Inf, and uniform random points in the box. Tables generated
 * with symmetry hold the half theta[m] >= 0 (mirror = 1 + m) and the runtime negates theta
 * outside it: the deepest points are searched in that half and written with their negated
 * copies, both on the same path. Every "deepest" vector is walked again before it is written,
 * and make_vectors fails if its path is not the leaf it was found for. Theta and u0 are
 * written as IEEE single bit patterns, so they reach the target exactly. For q31 tables
 * (FW_MPC_U_FRAC_BITS defined) they are the int32_t values themselves, and there is no NaN.
 *
 * A family (FW_MPC_FAMILY_N defined: fw_mpc.c schedules the members fw_l<k> on the rope length)
 * gets a rope length per vector, and its expected alpha(l): each member's deepest paths at its
 * grid length and between grid points, then theta as above with l random in the range, and
 * random theta at every grid length, between grid points, outside the range and NaN or Inf.
 * fw_members.h (targets/family_members.cmake) includes every member's C. */
#include <glpk.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fw_mpc_config.h"

#ifdef FW_MPC_FAMILY_N
#define FAMILY 1
/* The scheduling, then the members on the runtime compiled here, each evaluation counted (the
 * members' plane tests and evaluations per family call): the members' C, included rather than
 * linked, as the search reads their static tables. */
#include "fw_mpc.c"
#define EMPCC_REAL fw_real_t
#define EMPCC_INDEX uint16_t /* every member's: its tables' initialisers fail to compile otherwise */
#define EMPCC_N_THETA FW_MPC_N_THETA
#include "empcc_pwa.h"
static const struct empcc_pwa *T; /* the tables searched and walked */
static unsigned walk(const fw_real_t theta_in[], long *last, int *side);
/* Per family call: the plane tests and evaluations of the members, and each member's path. */
static unsigned member_tests, member_calls;
static struct member_path {
    const struct empcc_pwa *t;
    unsigned depth;
    long last;
    int side;
} member_path[2]; /* a blend evaluates two members */
static int counted_eval(const struct empcc_pwa *t, const fw_real_t theta[], fw_real_t *u0)
{
    const struct empcc_pwa *const saved = T;
    struct member_path *const m = &member_path[member_calls < 2 ? member_calls : 1];
    T = t;
    m->t = t;
    m->depth = walk(theta, &m->last, &m->side);
    member_tests += m->depth;
    ++member_calls;
    T = saved;
    return empcc_pwa_eval(t, theta, u0);
}
#define empcc_pwa_eval counted_eval
#include "fw_members.h"
#undef empcc_pwa_eval
static const struct empcc_pwa *const member_tables[FW_MPC_FAMILY_N] = {FW_MEMBER_TABLES};
#else
#define FAMILY 0
/* The controller itself, included rather than linked: the path search reads its static tables. */
#include "fw_mpc.c"
#endif

#define N FW_MPC_N_THETA
#define N_VECTORS 1000
#define N_DEEP 100       /* points on the deepest paths (each with its mirror image) */
#define N_CORNERS 16     /* 2^N corners of the box, and as many at twice the corner (clamped) */
#define N_OUTSIDE 32     /* random outside the box, each coordinate in twice the box */
#define MAX_DEPTH 64
#define SEED 0x5eed2024u

/* A family's vectors also vary the rope length: the kinds after NONFINITE are random theta at
 * rope lengths of these kinds (the first five: l random in the range). */
enum { RANDOM, DEEP, CORNER, OUTSIDE, NONFINITE, ROPE_GRID, ROPE_BETWEEN, ROPE_OUTSIDE, ROPE_NONFINITE, N_ALL_KINDS };
#define N_KINDS (FAMILY ? N_ALL_KINDS : ROPE_GRID)
static const char *const kind_name[N_ALL_KINDS] = {"random", "deepest", "corner", "outside", "nonfinite",
                                                   "l on the grid", "l between", "l outside", "l nonfinite"};

#ifdef FW_MPC_U_FRAC_BITS
#define Q31 1
#if FAMILY
#error "a family's tables are float or double"
#endif
static const struct empcc_pwa_q31 *const T = &fw_tables;
static const int frac[N] = {FW_MPC_THETA_FRAC_BITS_LIST};
#else
#define Q31 0
#if !FAMILY
static const struct empcc_pwa *const T = &fw_tables;
#endif
#endif
typedef fw_real_t value;
static value box_lo[N], box_hi[N]; /* the random points' box: T's; a family's, every member's */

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

/* A deepest vector's claim: the leaf below node (branch side) at depth, of member (a family's). */
struct leaf {
    unsigned depth;
    long node;
    int side, member;
};

struct vector {
    value theta[N];
    value rope; /* a family's rope length */
    int kind;
    struct leaf leaf; /* DEEP */
    value u0;         /* the host's results */
    int status;
    unsigned depth, members;
};
static struct vector vectors[N_VECTORS];
static unsigned n_vectors;

static struct vector *add(const value theta[N], value rope, int kind)
{
    struct vector *v;
    if (n_vectors == N_VECTORS) {
        fprintf(stderr, "make_vectors: more than %d vectors\n", N_VECTORS);
        exit(1);
    }
    v = &vectors[n_vectors++];
    memcpy(v->theta, theta, sizeof v->theta);
    v->rope = rope;
    v->kind = kind;
    return v;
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
    for (i = 0; i < N; ++i) theta[i] = value_of(i, uniform(real_of(i, box_lo[i]), real_of(i, box_hi[i])));
}

/* Plane tests fw_mpc_eval makes at theta (0 when non-finite): the runtime's clamp, mirror and
 * walk (empcc_pwa_eval, empcc_pwa_q31_eval), with its plane test. *last and *side: the last node
 * tested and the branch taken there. */
static int below(size_t plane, const value theta[N])
{
#if Q31
    int32_t xh[N], xl[N];
    const uint64_t bound = empcc_q31_prepare(theta, xh, xl);
    return empcc_q31_below(T, plane, xh, xl, bound);
#else
    return empcc_below(T, plane, theta);
#endif
}

static unsigned walk(const value theta_in[], long *last, int *side)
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
    /* The tables hold the half theta[mirror - 1] >= 0: the runtime walks -theta outside it
     * (exact in float, and in q31 as the box is symmetric). */
    if (T->mirror != 0 && theta[T->mirror - 1] < 0)
        for (i = 0; i < N; ++i) theta[i] = -theta[i];
#if defined(EMPCC_LATTICE) /* the facet tests, up to the first that fails; *last the last facet tested */
    (void)code;
    for (step = 0; step < T->n_planes; ++step) {
        *last = (long)step;
        *side = below(step, theta) ? 0 : 1;
        if (*side) return step + 1;
    }
#else
    for (step = 0; step < T->depth && code < T->n_tree; ++step) {
        *side = below(empcc_node_plane(T->tree, code), theta) ? 0 : 1;
        *last = (long)code;
        code = empcc_child(T->tree, T->n_tree, code, !*side);
    }
#endif
    return step;
}

#if !defined(EMPCC_LATTICE)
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
#endif
static struct found {
    value theta[N];
    struct leaf leaf;
} *deep; /* the points found */
static unsigned n_deep;

/* The stored plane p as a theta <= b in theta's units (q31: A x <= B with x_i = theta_i 2^f_i);
 * returns b. */
static double stored_plane(size_t p, double a[N])
{
    unsigned i;
#if Q31
    for (i = 0; i < N; ++i) a[i] = ldexp(65536.0 * T->planes[2 * (p * N + i)] + T->planes[2 * (p * N + i) + 1], frac[i]);
    return (double)T->plane_b[p];
#else
    for (i = 0; i < N; ++i) a[i] = T->planes[p * (N + 1) + i];
    return T->planes[p * (N + 1) + N];
#endif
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

#if defined(EMPCC_LATTICE)
/* A lattice does the same work at every theta of the feasible set, the half its tables hold:
 * every facet test and every law. Its deepest points: for each facet a point on it (its test
 * then falls to the near-plane path, the costliest), then random points of the half box that
 * pass every facet; each claims all n_planes tests (node: the last facet, side 0). Without
 * facets every theta of the box does the same work: no deepest vector. */
static int find_deep(unsigned want)
{
    value theta[N];
    unsigned p, tries, i;
    long last;
    int side;
    const unsigned m = T->mirror; /* 1 + the axis of the half, or 0 */
    if (T->n_planes == 0) return 0; /* no facet: every theta of the box is as deep */
    free(deep);
    deep = malloc(want * sizeof *deep);
    if (!deep) exit(1);
    n_deep = 0;
    for (tries = 0; n_deep < want && tries < 100 * want; ++tries) {
        random_in_box(theta);
        if (m != 0 && theta[m - 1] < 0) theta[m - 1] = -theta[m - 1];
        p = tries % (T->n_planes + 1);
        if (p < T->n_planes) { /* onto facet p: theta - (a theta - b) a, a a unit normal */
            double a[N], s = 0;
            const double b = stored_plane(p, a);
            {
                double aa = 0;
                for (i = 0; i < N; ++i) {
                    s += a[i] * real_of(i, theta[i]);
                    aa += a[i] * a[i];
                }
                for (i = 0; i < N; ++i) theta[i] = value_of(i, real_of(i, theta[i]) - (s - b) / aa * a[i]);
            }
        }
        if (walk(theta, &last, &side) != T->n_planes || side != 0) continue;
        memcpy(deep[n_deep].theta, theta, sizeof theta);
        deep[n_deep].leaf.depth = T->n_planes;
        deep[n_deep].leaf.node = T->n_planes ? (long)T->n_planes - 1 : -1;
        deep[n_deep].leaf.side = 0;
        deep[n_deep].leaf.member = -1;
        ++n_deep;
    }
    return n_deep > 0;
}

static const struct found *deep_point(unsigned i) { return &deep[i]; }

static void note_depths(char *note, size_t size)
{
    snprintf(note, size, " a lattice: %u facet tests and %u laws at every point of the feasible set (%u found)",
             (unsigned)T->n_planes, (unsigned)T->n_laws, n_deep);
}
#else
/* A point of the leaf below node (branch side) at depth, kept if the float walk reaches it. */
static void search_leaf(EMPCC_INDEX node, int side, unsigned depth)
{
    value theta[N];
    long last;
    int last_side;
    if (chebyshev_centre(2 * N + depth, theta) && walk(theta, &last, &last_side) == depth &&
        last == (long)node && last_side == side) {
        struct found *const f = &deep[n_deep++];
        memcpy(f->theta, theta, sizeof theta);
        f->leaf.depth = depth;
        f->leaf.node = (long)node;
        f->leaf.side = side;
        f->leaf.member = -1;
        ++found_at[depth];
    }
}

static void visit(EMPCC_INDEX node, unsigned depth)
{
    const size_t p = empcc_node_plane(T->tree, node);
    double a[N], norm = 0;
    const double b = stored_plane(p, a);
    int side;
    unsigned i;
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


/* Points on the deepest paths of T's tree into deep[0 .. n_deep): on every leaf of its deepest
 * levels that hold at least want leaves. 0 if it has none (a tree of one leaf). A leaf's cell is
 * the box the tables cover, then the tests on its path: with a mirror (1 + m) the half
 * theta[m] >= 0, as the tree says nothing of the other half (the runtime mirrors it). */
static int find_deep(unsigned want)
{
    unsigned i, d, n_leaves = 0;
    memset(leaves_at, 0, sizeof leaves_at);
    memset(found_at, 0, sizeof found_at);
    search_from = MAX_DEPTH + 1;
    n_deep = 0;
    if (T->root >= T->n_tree) return 0;
    for (i = 0; i < 2 * N; ++i) { /* theta_k <= hi_k, -theta_k <= -lo_k (lo_m = 0 with the mirror) */
        const unsigned k = i / 2;
        memset(&cell[i], 0, sizeof cell[i]);
        cell[i].a[k] = i % 2 ? -1.0 : 1.0;
        cell[i].b = i % 2 == 0 ? real_of(k, T->box_hi[k]) : T->mirror == 1 + k ? 0.0 : -real_of(k, T->box_lo[k]);
    }
    /* Count the leaves per depth, then search a point on every leaf of the deepest levels. */
    visit(T->root, 0);
    for (d = MAX_DEPTH; d > 0 && n_leaves < want; --d) n_leaves += leaves_at[d];
    search_from = d + 1;
    free(deep);
    deep = malloc(n_leaves * sizeof *deep);
    if (!deep) exit(1);
    memset(leaves_at, 0, sizeof leaves_at);
    visit(T->root, 0);
    return 1;
}

/* The i-th of the deep points, deepest first, then in tree order (i < n_deep). */
static const struct found *deep_point(unsigned i)
{
    unsigned d, j;
    for (d = T->depth; d >= search_from; --d)
        for (j = 0; j < n_deep; ++j)
            if (deep[j].leaf.depth == d && i-- == 0) return &deep[j];
    return NULL;
}

/* The leaves per depth find_deep counted, deepest first (points found on them / leaves). */
static void note_depths(char *note, size_t size)
{
    unsigned d;
    size_t n = 0;
    note[0] = 0;
    for (d = T->depth; d >= search_from && n < size; --d)
        n += (size_t)snprintf(note + n, size - n, " depth %u: %u/%u", d, found_at[d], leaves_at[d]);
}
#endif /* EMPCC_LATTICE */

#if FAMILY
static const fw_real_t rope_list[FW_MPC_FAMILY_N] = {FW_MPC_ROPE_LIST};
#define N_DEEP_MEMBER ((N_DEEP + FW_MPC_FAMILY_N - 1) / FW_MPC_FAMILY_N)
#define N_ROPE_GRID 100    /* random theta at the grid lengths and the switch points, and next to them */
#define N_ROPE_BETWEEN 100 /* random theta between grid points */
#define N_ROPE_OUTSIDE 40
#define N_ROPE_NONFINITE 20

#ifdef FW_MPC_SWITCH_LIST /* select */
static const fw_real_t switch_list[FW_MPC_FAMILY_N - 1] = {FW_MPC_SWITCH_LIST};
#endif

/* A random rope length at which member k is evaluated: select, its own interval between the
 * switch points; blend, between l_(k-1) and l_(k+1) (with a neighbour, but at l_k). */
static value rope_near(unsigned k)
{
#ifdef FW_MPC_SWITCH_LIST
    const double lo = k > 0 ? switch_list[k - 1] : FW_MPC_ROPE_MIN;
    const double hi = k + 1 < FW_MPC_FAMILY_N ? switch_list[k] : FW_MPC_ROPE_MAX;
#else
    const double lo = rope_list[k > 0 ? k - 1 : k], hi = rope_list[k + 1 < FW_MPC_FAMILY_N ? k + 1 : k];
#endif
    const value l = (value)uniform(lo, hi);
    return l < hi ? l : (value)lo; /* select: hi is the next member's */
}

static value rope_in_range(void) { return (value)uniform(FW_MPC_ROPE_MIN, FW_MPC_ROPE_MAX); }

static value rope_any(void) { return rope_in_range(); }

/* Rope lengths where the selection changes or a member is evaluated alone: the grid (its ends
 * the range's) and the switch points, each with its float neighbours. */
static const fw_real_t *rope_special(unsigned *n)
{
    static fw_real_t l[3 * (2 * FW_MPC_FAMILY_N - 1)];
    unsigned i;
    *n = 0;
    for (i = 0; i < 2 * FW_MPC_FAMILY_N - 1; ++i) {
        fw_real_t x;
        if (i % 2 == 0) x = rope_list[i / 2];
#ifdef FW_MPC_SWITCH_LIST
        else x = switch_list[i / 2];
#else
        else continue;
#endif
        l[(*n)++] = x;
        if (x > FW_MPC_ROPE_MIN) l[(*n)++] = nextafterf(x, -INFINITY);
        if (x < FW_MPC_ROPE_MAX) l[(*n)++] = nextafterf(x, INFINITY);
    }
    return l;
}
#else
static value rope_any(void) { return 0; }
#endif

/* The path of v's evaluation through the tables of its claimed leaf (a family's: that member's,
 * as the scheduling hands it theta): plane tests, the last node tested and the branch taken
 * there. 0 if that member is not evaluated. */
static int path_of(const struct vector *v, struct leaf *path)
{
#if FAMILY
    unsigned c;
    value u0;
    member_tests = member_calls = 0;
    fw_mpc_eval(v->theta, v->rope, &u0);
    for (c = 0; c < member_calls && c < 2; ++c)
        if (member_path[c].t == member_tables[v->leaf.member]) {
            path->depth = member_path[c].depth;
            path->node = member_path[c].last;
            path->side = member_path[c].side;
            return 1;
        }
    return 0;
#else
    path->depth = walk(v->theta, &path->node, &path->side);
    return 1;
#endif
}

/* v (DEEP) reaches the leaf it claims. */
static int on_its_leaf(const struct vector *v)
{
    struct leaf path;
    return path_of(v, &path) && path.depth == v->leaf.depth && path.node == v->leaf.node && path.side == v->leaf.side;
}

/* A deepest vector at theta (and rope) for the point f found on a leaf of member's tables
 * (-1: the controller's), kept only if its evaluation reaches that leaf. */
static int add_deep(const struct found *f, int member, const value theta[N], value rope)
{
    struct vector *const v = add(theta, rope, DEEP);
    v->leaf = f->leaf;
    v->leaf.member = member;
    if (on_its_leaf(v)) return 1;
    --n_vectors;
    return 0;
}

#if FAMILY
static const fw_real_t alpha_list[FW_MPC_FAMILY_N] = {FW_MPC_ALPHA_LIST};

/* Member k's deep point f, or its mirror image (sign -1), at rope length l. A blend hands a
 * member w1 (the last parameter) scaled by alpha_k / alpha(l), so w1 is scaled by the inverse,
 * then moved by an ulp or two until the member receives a point of f's leaf (at l_k, and in a
 * select family, the factor is 1). */
static void add_deep_at(const struct found *f, unsigned k, value sign, value l)
{
    value theta[N], w1;
    unsigned i;
    int step;
    for (i = 0; i < N; ++i) theta[i] = sign * f->theta[i];
    w1 = (value)((double)theta[N - 1] * ((double)fw_mpc_alpha(l) / (double)alpha_list[k]));
    for (step = 0; step < 9; ++step) { /* w1, then 1, -1, 2, -2 ... ulps from it */
        int j;
        theta[N - 1] = w1;
        for (j = 0; j < (step + 1) / 2; ++j) theta[N - 1] = nextafterf(theta[N - 1], step % 2 ? INFINITY : -INFINITY);
        if (add_deep(f, (int)k, theta, l)) return;
    }
}
#endif

int main(int argc, char **argv)
{
    unsigned i, j, n_kind[N_ALL_KINDS] = {0}, n_wrong = 0;
    value theta[N];
    FILE *out;
#if FAMILY
    unsigned k;
    static char member_note[FW_MPC_FAMILY_N][512];
    unsigned n_special;
    const fw_real_t *special = rope_special(&n_special);
#else
    static char note[512];
#endif

    if (argc != 2) {
        fprintf(stderr, "usage: %s OUT.h\n", argv[0]);
        return 1;
    }
#if FAMILY
    for (i = 0; i < N; ++i) {
        box_lo[i] = member_tables[0]->box_lo[i];
        box_hi[i] = member_tables[0]->box_hi[i];
    }
    /* Member k's deepest paths at l_k (member k alone) and next to it (with a neighbour or in
     * its own interval); random theta in the box common to the members. */
    for (k = 0; k < FW_MPC_FAMILY_N; ++k) {
        T = member_tables[k];
        if (T->depth > MAX_DEPTH) {
            fprintf(stderr, "make_vectors: member %u's tree is deeper than %d\n", k, MAX_DEPTH);
            return 1;
        }
        for (i = 0; i < N; ++i) {
            if (T->box_lo[i] > box_lo[i]) box_lo[i] = T->box_lo[i];
            if (T->box_hi[i] < box_hi[i]) box_hi[i] = T->box_hi[i];
        }
        if (!find_deep(N_DEEP_MEMBER)) {
            snprintf(member_note[k], sizeof member_note[k], " one leaf (no deepest vector)");
            continue;
        }
        note_depths(member_note[k], sizeof member_note[k]);
        for (i = 0; i < N_DEEP_MEMBER && i < n_deep; ++i) {
            const struct found *const f = deep_point(i);
            const value l = rope_near(k);
            add_deep_at(f, k, 1, rope_list[k]);
            add_deep_at(f, k, 1, l);
            if (T->mirror != 0) {
                add_deep_at(f, k, -1, rope_list[k]);
                add_deep_at(f, k, -1, l);
            }
        }
    }
#else
#if !defined(EMPCC_LATTICE)
    if (T->root >= T->n_tree || T->depth > MAX_DEPTH) {
        fprintf(stderr, "make_vectors: a tree of one leaf or deeper than %d\n", MAX_DEPTH);
        return 1;
    }
#endif
    memcpy(box_lo, T->box_lo, sizeof box_lo);
    memcpy(box_hi, T->box_hi, sizeof box_hi);
    find_deep(N_DEEP);
    note_depths(note, sizeof note);
    for (i = 0; i < N_DEEP && i < n_deep; ++i) {
        const struct found *const f = deep_point(i);
        add_deep(f, -1, f->theta, 0);
        if (T->mirror != 0) { /* the runtime negates it back onto f's path */
            for (j = 0; j < N; ++j) theta[j] = -f->theta[j];
            add_deep(f, -1, theta, 0);
        }
    }
#endif
    for (i = 0; i < N_CORNERS; ++i) {
        for (j = 0; j < N; ++j) theta[j] = (i >> j) & 1 ? box_hi[j] : box_lo[j];
        add(theta, rope_any(), CORNER);
        for (j = 0; j < N; ++j) theta[j] *= 2;
        add(theta, rope_any(), OUTSIDE);
    }
    for (i = 0; i < N_OUTSIDE; ++i) {
        int outside = 0;
        while (!outside) {
            for (j = 0; j < N; ++j) {
                theta[j] = value_of(j, uniform(2.0 * real_of(j, box_lo[j]), 2.0 * real_of(j, box_hi[j])));
                outside |= theta[j] < box_lo[j] || theta[j] > box_hi[j];
            }
        }
        add(theta, rope_any(), OUTSIDE);
    }
#if !Q31
    for (i = 0; i < N; ++i) {
        static const unsigned nonfinite[] = {0x7fc00000u, 0x7f800000u, 0xff800000u}; /* NaN, +-Inf */
        for (j = 0; j < sizeof nonfinite / sizeof nonfinite[0]; ++j) {
            random_in_box(theta); /* and one coordinate NaN or infinite */
            theta[i] = from_bits(nonfinite[j]);
            add(theta, rope_any(), NONFINITE);
        }
    }
    random_in_box(theta);
    theta[N - 1] = from_bits(0xffc00001u); /* a negative NaN with a payload */
    add(theta, rope_any(), NONFINITE);
#endif
#if FAMILY
    for (i = 0; i < N_ROPE_GRID; ++i) {
        random_in_box(theta);
        add(theta, special[i % n_special], ROPE_GRID);
    }
    for (i = 0; i < N_ROPE_BETWEEN; ++i) { /* midway, then anywhere between two grid points */
        const unsigned g = i % (FW_MPC_FAMILY_N - 1);
        const fw_real_t lo = rope_list[g], hi = rope_list[g + 1];
        random_in_box(theta);
        add(theta, i < FW_MPC_FAMILY_N - 1 ? (lo + hi) / 2 : (value)uniform(lo, hi), ROPE_BETWEEN);
    }
    for (i = 0; i < N_ROPE_OUTSIDE; ++i) {
        static const fw_real_t outside[] = {0, -0.0f, -1, 1e-30f, 0x1p-149f, 1e3f, -3.4028235e38f, 3.4028235e38f};
        fw_real_t l;
        if (i == 0) l = nextafterf(FW_MPC_ROPE_MIN, -INFINITY);
        else if (i == 1) l = nextafterf(FW_MPC_ROPE_MAX, INFINITY);
        else if (i < 2 + sizeof outside / sizeof outside[0]) l = outside[i - 2];
        else if (i % 2) l = (value)uniform(-2.0 * FW_MPC_ROPE_MAX, FW_MPC_ROPE_MIN);
        else l = (value)uniform(FW_MPC_ROPE_MAX, 4.0 * FW_MPC_ROPE_MAX);
        if (l == FW_MPC_ROPE_MIN) continue; /* uniform's closed end */
        random_in_box(theta);
        add(theta, l, ROPE_OUTSIDE);
    }
    for (i = 0; i < N_ROPE_NONFINITE; ++i) { /* NaN, +-Inf, a negative NaN with a payload, a signalling NaN */
        static const unsigned nonfinite[] = {0x7fc00000u, 0x7f800000u, 0xff800000u, 0xffc00001u, 0x7f800001u};
        random_in_box(theta);
        if (i == N_ROPE_NONFINITE - 1) theta[0] = from_bits(0x7fc00000u); /* and theta NaN */
        add(theta, from_bits(nonfinite[i % (sizeof nonfinite / sizeof nonfinite[0])]), ROPE_NONFINITE);
    }
#endif
    while (n_vectors < N_VECTORS) {
        random_in_box(theta);
        add(theta, rope_any(), RANDOM);
    }

    /* The host's results; and every deepest vector walked once more as recorded: its path must
     * end at the leaf it was found for (so the depth written is that leaf's). */
    for (i = 0; i < n_vectors; ++i) {
        struct vector *const v = &vectors[i];
        struct leaf path;
#if FAMILY
        member_tests = member_calls = 0;
        v->status = fw_mpc_eval(v->theta, v->rope, &v->u0);
        v->depth = member_tests;
        v->members = member_calls;
#else
        v->status = fw_mpc_eval(v->theta, &v->u0);
        v->depth = walk(v->theta, &path.node, &path.side);
        v->members = 1;
#endif
        if (v->kind != DEEP) continue;
        if (!path_of(v, &path)) { /* the member is not evaluated */
            path.depth = 0;
            path.node = -1;
            path.side = 0;
        }
        if ((path.depth != v->leaf.depth || path.node != v->leaf.node || path.side != v->leaf.side) && ++n_wrong <= 20) {
            if (FAMILY) fprintf(stderr, "make_vectors: vector %u (deepest, of member %d)", i, v->leaf.member);
            else fprintf(stderr, "make_vectors: vector %u (deepest)", i);
            fprintf(stderr, " is not on the path it was found for: %u plane tests ending below node %ld, side %d; "
                            "its leaf: depth %u below node %ld, side %d\n",
                    path.depth, path.node, path.side, v->leaf.depth, v->leaf.node, v->leaf.side);
        }
    }
    if (n_wrong) {
        fprintf(stderr, "make_vectors: %u deepest vectors off their paths; %s not written\n", n_wrong, argv[1]);
        return 1;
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
#if FAMILY
    fprintf(out, " (random: uniform in the box common to the members, l uniform in the range, seed 0x%x).\n"
                 " * A family of %d members, scheduling %s, at most %d plane tests per call. Per member, its\n"
                 " * tree, then leaves per depth, deepest first (points found on them / leaves):\n",
            SEED, FW_MPC_FAMILY_N, FW_MPC_SCHEDULING, FW_MPC_TREE_DEPTH);
    for (k = 0; k < FW_MPC_FAMILY_N; ++k)
        fprintf(out, " *   member %u (l = %.9g m): %u table entries, depth %u;%s\n", k, rope_list[k],
                (unsigned)member_tables[k]->n_tree, member_tables[k]->depth, member_note[k]);
    fprintf(out, " * The deepest found of each member (in the half its tables hold, with a mirror), and their\n"
                 " * mirror images, at its grid length and at one next to it, are the \"deepest\" vectors. */\n");
    fprintf(out, "#ifndef FW_VECTORS_H\n#define FW_VECTORS_H\n\n#include <stdint.h>\n\n"
                 "#define FW_VEC_N %u\n#define FW_VEC_TREE_DEPTH %u\n",
            n_vectors, (unsigned)FW_MPC_TREE_DEPTH);
#else
#if defined(EMPCC_LATTICE)
    fprintf(out, " (random: uniform in the box, seed 0x%x).\n *%s", SEED, note);
#else
    fprintf(out, " (random: uniform in the box, seed 0x%x).\n * Tree of %u table entries, depth %u. "
                 "Leaves per depth, deepest first (points found on them / leaves):\n *  %s",
            SEED, (unsigned)T->n_tree, T->depth, note);
#endif
    if (T->mirror != 0)
        fprintf(out, "\n * Points of the half theta[%u] >= 0 the tables hold; the %u \"deepest\" vectors are the "
                     "deepest found\n * and their mirror images (-theta, which the runtime negates back onto the "
                     "same path). */\n", T->mirror - 1, n_kind[DEEP]);
    else
        fprintf(out, "\n * The %u deepest found are the \"deepest\" vectors. */\n", n_kind[DEEP]);
    fprintf(out, "#ifndef FW_VECTORS_H\n#define FW_VECTORS_H\n\n#include <stdint.h>\n\n"
                 "#define FW_VEC_N %u\n#define FW_VEC_TREE_DEPTH %u\n",
            n_vectors, T->depth);
#endif
    fprintf(out, "\nstatic const char *const fw_vec_kind_name[%d] = {", N_KINDS);
    for (i = 0; i < N_KINDS; ++i) fprintf(out, "\"%s\"%s", kind_name[i], i + 1 < N_KINDS ? ", " : "};\n\n");
    fprintf(out, "struct fw_vector {\n    uint32_t theta[%d]; /* bit patterns */\n", N);
#if FAMILY
    fprintf(out, "    uint32_t rope;     /* bit pattern of the rope length */\n"
                 "    uint32_t alpha;    /* bit pattern of the host's fw_mpc_alpha(rope) */\n");
#endif
    fprintf(out, "    uint32_t u0;       /* bit pattern of the host's u0 */\n"
                 "    uint8_t status;    /* the host's status */\n"
                 "    uint8_t depth;     /* plane tests on its tree path%s */\n"
                 "    uint8_t kind;      /* index into fw_vec_kind_name */\n",
            FAMILY ? "s, all members evaluated" : "");
#if FAMILY
    fprintf(out, "    uint8_t members;   /* members evaluated */\n");
#endif
    fprintf(out, "};\n\nstatic const struct fw_vector fw_vectors[FW_VEC_N] = {\n");
    for (i = 0; i < n_vectors; ++i) {
        const struct vector *const v = &vectors[i];
        fprintf(out, "    {{");
        for (j = 0; j < N; ++j) fprintf(out, "0x%08xu%s", bits(v->theta[j]), j + 1 < N ? ", " : "");
#if FAMILY
        fprintf(out, "}, 0x%08xu, 0x%08xu", bits(v->rope), bits(fw_mpc_alpha(v->rope)));
#else
        fprintf(out, "}");
#endif
        fprintf(out, ", 0x%08xu, %d, %u, %d", bits(v->u0), v->status, v->depth, v->kind);
#if FAMILY
        fprintf(out, ", %u", v->members);
#endif
        fprintf(out, "},\n");
    }
    /* The claims, for a check against the runtime itself (targets/check_vectors.c), not for the
     * firmware. */
    fprintf(out, "};\n\n#ifdef FW_VEC_CLAIMS\n/* Per vector: the depth of the leaf a \"deepest\" vector "
                 "was found on (0: not deepest), and whose\n * tables hold it (a family's member; -1: the "
                 "controller's). */\nstatic const struct fw_vec_claim {\n    uint8_t depth;\n"
                 "    int8_t member;\n} fw_vec_claims[FW_VEC_N] = {");
    for (i = 0; i < n_vectors; ++i)
        fprintf(out, "%s{%u, %d}%s", i % 8 ? " " : "\n    ", vectors[i].kind == DEEP ? vectors[i].leaf.depth : 0,
                vectors[i].kind == DEEP ? vectors[i].leaf.member : -1, i + 1 < n_vectors ? "," : "\n};\n#endif\n");
    fprintf(out, "\n#endif\n");
    return fclose(out) != 0;
}
