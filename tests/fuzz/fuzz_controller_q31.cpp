// libFuzzer target: the tests' fixed-point controller (tq: c = 5, q31) on any int32_t theta,
// built with UBSan, which reports any signed overflow in the runtime's 32-bit sums. Whatever
// theta holds, eval must return a documented status (never NONFINITE: integers have no NaN) and
// a u0 in [U_MIN, U_MAX], u_safe wherever no law applies.
#include "tq_mpc.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    tq_real_t theta[TQ_MPC_N_THETA] = {0};
    std::memcpy(theta, data, size < sizeof theta ? size : sizeof theta);
    tq_real_t u0 = 12345;
    const int status = tq_mpc_eval(theta, &u0);
    if (status & ~(TQ_MPC_CLAMPED | TQ_MPC_NO_REGION)) std::abort();
    if (u0 < TQ_MPC_U_MIN || u0 > TQ_MPC_U_MAX) std::abort();
    if ((status & TQ_MPC_NO_REGION) && u0 != TQ_MPC_U_SAFE) std::abort();
    return 0;
}
