// libFuzzer target: the tests' float controllers (c = 5: tf a tree, lf a lattice) on any bit
// pattern of theta. Whatever theta holds (NaN, Inf, subnormals, huge values), eval must return a
// documented status and a finite u0 in [U_MIN, U_MAX]; u_safe wherever no law applies.
#include "lf_mpc.h"
#include "tf_mpc.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace {

template <class Real>
void check(int (*eval)(const Real*, Real*), const std::uint8_t* data, std::size_t size, Real u_min, Real u_max,
           Real u_safe) {
    Real theta[TF_MPC_N_THETA] = {0};
    std::memcpy(theta, data, size < sizeof theta ? size : sizeof theta);
    Real u0 = 12345;
    const int status = eval(theta, &u0);
    const int known = TF_MPC_CLAMPED | TF_MPC_NO_REGION | TF_MPC_NONFINITE | TF_MPC_BAD_TABLE;
    if (status & ~known) std::abort();
    if (!std::isfinite(u0) || u0 < u_min || u0 > u_max) std::abort();
    if ((status & (TF_MPC_NO_REGION | TF_MPC_NONFINITE | TF_MPC_BAD_TABLE)) && u0 != u_safe) std::abort();
    if (status & TF_MPC_BAD_TABLE) std::abort();  // generated tables are never found corrupt
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static_assert(TF_MPC_N_THETA == LF_MPC_N_THETA, "one crane");
    check<tf_real_t>(tf_mpc_eval, data, size, TF_MPC_U_MIN, TF_MPC_U_MAX, TF_MPC_U_SAFE);
    check<lf_real_t>(lf_mpc_eval, data, size, LF_MPC_U_MIN, LF_MPC_U_MAX, LF_MPC_U_SAFE);
    return 0;
}
