/* check_vectors.c: the depths fw_vectors.h records, against the plane tests of the runtime itself.
 * Compiled with -finstrument-functions, so every entry into the runtime's plane test
 * (empcc_below; q31: empcc_q31_below) is counted: the count is the path of the real
 * empcc_pwa_eval, its clamp and mirror included, and owes nothing to make_vectors' own walk.
 *
 *   check_vectors       (fw_vectors.h, the controller's C and a family's fw_members.h built in)
 *
 * Per vector, status and u0 must be make_vectors' and the plane tests its recorded depth; a
 * "deepest" vector's tests in the tables holding its leaf (a family's: that member's evaluation)
 * must be the depth of the leaf it was found on. Exits 1 naming every vector that differs. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fw_mpc_config.h"
#include "fw_mpc.c"
#ifdef FW_MPC_FAMILY_N
#define FAMILY 1
#define N_MEMBERS FW_MPC_FAMILY_N
/* The members on one runtime, as make_vectors.c compiles them. */
#define EMPCC_REAL fw_real_t
#define EMPCC_INDEX uint16_t
#define EMPCC_N_THETA FW_MPC_N_THETA
#include "empcc_pwa.h"
#include "fw_members.h"
#else
#define FAMILY 0
#define N_MEMBERS 1
#endif
#define FW_VEC_CLAIMS
#include "fw_vectors.h"

#ifdef FW_MPC_U_FRAC_BITS
#define PLANE_TEST empcc_q31_below
#else
#define PLANE_TEST empcc_below
#endif

static unsigned tests, member_tests[N_MEMBERS];
static int member; /* the member evaluated last (a family's), 0 for a single controller */

void __cyg_profile_func_enter(void *fn, void *site) __attribute__((no_instrument_function));
void __cyg_profile_func_exit(void *fn, void *site) __attribute__((no_instrument_function));

void __cyg_profile_func_enter(void *fn, void *site)
{
    (void)site;
    if ((uintptr_t)fn == (uintptr_t)&PLANE_TEST) {
        ++tests;
        ++member_tests[member];
    }
#if FAMILY
    else {
        int k;
        for (k = 0; k < N_MEMBERS; ++k)
            if ((uintptr_t)fn == (uintptr_t)fw_members[k]) member = k;
    }
#endif
}

void __cyg_profile_func_exit(void *fn, void *site)
{
    (void)fn;
    (void)site;
}

static fw_real_t from_bits(uint32_t u)
{
    fw_real_t x;
    memcpy(&x, &u, sizeof x);
    return x;
}

int main(void)
{
    unsigned i, k, n_wrong = 0, n_deep = 0, all_tests = 0, deep_min = 255, deep_max = 0;
    for (i = 0; i < FW_VEC_N; ++i) {
        const struct fw_vector *const v = &fw_vectors[i];
        const struct fw_vec_claim *const c = &fw_vec_claims[i];
        const int deepest = strcmp(fw_vec_kind_name[v->kind], "deepest") == 0;
        fw_real_t theta[FW_MPC_N_THETA], u0;
        int status;
        for (k = 0; k < FW_MPC_N_THETA; ++k) theta[k] = from_bits(v->theta[k]);
        tests = 0;
        member = 0;
        memset(member_tests, 0, sizeof member_tests);
#if FAMILY
        status = fw_mpc_eval(theta, from_bits(v->rope), &u0);
#else
        status = fw_mpc_eval(theta, &u0);
#endif
        all_tests += tests;
        if (status != v->status || !(u0 == from_bits(v->u0))) { /* +0 = -0 */
            printf("vector %u (%s): status %d, u0 %.9g; fw_vectors.h: %d, %.9g\n", i, fw_vec_kind_name[v->kind], status,
                   (double)u0, v->status, (double)from_bits(v->u0));
            ++n_wrong;
        }
        if (tests != v->depth) {
            printf("vector %u (%s): empcc_pwa_eval made %u plane tests; fw_vectors.h records %u\n", i,
                   fw_vec_kind_name[v->kind], tests, v->depth);
            ++n_wrong;
        }
        if (deepest != (c->depth != 0)) {
            printf("vector %u (%s): %s claim of a leaf\n", i, fw_vec_kind_name[v->kind], deepest ? "no" : "a");
            ++n_wrong;
        }
        if (!deepest) continue;
        ++n_deep;
        k = c->member < 0 ? 0 : (unsigned)c->member;
        if (k >= N_MEMBERS || member_tests[k] != c->depth) {
            printf("vector %u (deepest): found on a leaf of depth %u (member %d), but its evaluation there made %u plane "
                   "tests\n", i, c->depth, c->member, k < N_MEMBERS ? member_tests[k] : 0);
            ++n_wrong;
        }
        if (c->depth < deep_min) deep_min = c->depth;
        if (c->depth > deep_max) deep_max = c->depth;
    }
    if (FW_VEC_TREE_DEPTH > 0 && all_tests == 0) {
        printf("no plane test counted: is this built with -finstrument-functions?\n");
        return 1;
    }
    printf("%u vectors, %u plane tests in all, counted in the runtime's own evaluation: %u differ from "
           "fw_vectors.h\n",
           FW_VEC_N, all_tests, n_wrong);
    if (n_deep) printf("%u deepest vectors, on leaves of depths %u to %u (tree depth %u)\n", n_deep, deep_min, deep_max,
                       FW_VEC_TREE_DEPTH);
    return n_wrong != 0;
}
