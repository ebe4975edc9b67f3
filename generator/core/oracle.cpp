#include "core/oracle.hpp"

#include <algorithm>

namespace empcc {

double QPSolution::kkt_residual() const { return std::max({stationarity, primal, complementarity}); }

std::vector<std::uint16_t> QPSolution::optimal_active_set() const {
    std::vector<std::uint16_t> W;
    for (int a : active)
        if (lambda(a) > 0) W.push_back(static_cast<std::uint16_t>(a));
    return W;
}

}  // namespace empcc
