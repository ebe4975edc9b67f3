// libFuzzer target: an emitted controller (the tests' tf: c = 5, float) on any bit pattern of
// theta. Whatever theta holds (NaN, Inf, subnormals, huge values), eval must return a
// documented status and a finite u0 in [U_MIN, U_MAX]; u_safe wherever no law applies.
#include "tf_mpc.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    tf_real_t theta[TF_MPC_N_THETA] = {0};
    std::memcpy(theta, data, size < sizeof theta ? size : sizeof theta);
    tf_real_t u0 = 12345;
    const int status = tf_mpc_eval(theta, &u0);
    const int known = TF_MPC_CLAMPED | TF_MPC_NO_REGION | TF_MPC_NONFINITE | TF_MPC_BAD_TABLE;
    if (status & ~known) std::abort();
    if (!std::isfinite(u0) || u0 < TF_MPC_U_MIN || u0 > TF_MPC_U_MAX) std::abort();
    if ((status & (TF_MPC_NO_REGION | TF_MPC_NONFINITE | TF_MPC_BAD_TABLE)) && u0 != TF_MPC_U_SAFE) std::abort();
    if (status & TF_MPC_BAD_TABLE) std::abort();  // generated tables never end a walk outside a leaf
    return 0;
}
