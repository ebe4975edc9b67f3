// libFuzzer target: the tests' fixed-point controllers (c = 5, q31: tq a tree, lq a lattice) on
// any int32_t theta, built with UBSan, which reports any signed overflow in the runtime's 32-bit
// sums. Whatever theta holds, eval must return a documented status (never NONFINITE: integers
// have no NaN) and a u0 in [U_MIN, U_MAX], u_safe wherever no law applies.
#include "lq_mpc.h"
#include "tq_mpc.h"

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

namespace {

void check(int (*eval)(const std::int32_t*, std::int32_t*), const std::uint8_t* data, std::size_t size,
           std::int32_t u_min, std::int32_t u_max, std::int32_t u_safe) {
    std::int32_t theta[TQ_MPC_N_THETA] = {0};
    std::memcpy(theta, data, size < sizeof theta ? size : sizeof theta);
    std::int32_t u0 = 12345;
    const int status = eval(theta, &u0);
    if (status & ~(TQ_MPC_CLAMPED | TQ_MPC_NO_REGION)) std::abort();
    if (u0 < u_min || u0 > u_max) std::abort();
    if ((status & TQ_MPC_NO_REGION) && u0 != u_safe) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static_assert(TQ_MPC_N_THETA == LQ_MPC_N_THETA, "one crane");
    check(tq_mpc_eval, data, size, TQ_MPC_U_MIN, TQ_MPC_U_MAX, TQ_MPC_U_SAFE);
    check(lq_mpc_eval, data, size, LQ_MPC_U_MIN, LQ_MPC_U_MAX, LQ_MPC_U_SAFE);
    return 0;
}
