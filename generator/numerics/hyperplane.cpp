#include "numerics/hyperplane.hpp"

#include "core/hash.hpp"

#include <cmath>

namespace empcc::hyperplane {

Eigen::VectorXd canonical(const Eigen::RowVectorXd& g, double w, int& side) {
    Eigen::VectorXd gw(g.size() + 1);
    gw << g.transpose(), w;
    Eigen::Index lead = 0;
    g.cwiseAbs().maxCoeff(&lead);
    side = g(lead) < 0 ? -1 : 1;
    if (side < 0) gw = -gw;
    return gw;
}

std::uint64_t key(const Eigen::RowVectorXd& g, double w, double quantum, int& side) {
    return keys_near(canonical(g, w, side), quantum, 0).front();
}

bool same(const Eigen::RowVectorXd& g1, double w1, const Eigen::RowVectorXd& g2, double w2, double tol) {
    return (g1 - g2).cwiseAbs().maxCoeff() <= tol && std::abs(w1 - w2) <= tol;
}

std::vector<std::uint64_t> keys_near(const Eigen::VectorXd& gw, double quantum, double tol) {
    // Every combination of the cells of gw(k) - tol and gw(k) + tol (one cell for most entries).
    std::vector<std::vector<long long>> cells{{}};
    for (Eigen::Index k = 0; k < gw.size(); ++k) {
        const long long own = std::llround(gw(k) / quantum);
        const long long lo = std::llround((gw(k) - tol) / quantum), hi = std::llround((gw(k) + tol) / quantum);
        const std::size_t n = cells.size();
        for (std::size_t c = 0; c < n; ++c)
            for (const long long other : {lo, hi})
                if (other != own) {
                    cells.push_back(cells[c]);
                    cells.back().push_back(other);
                }
        for (std::size_t c = 0; c < n; ++c) cells[c].push_back(own);
    }
    std::vector<std::uint64_t> keys;
    keys.reserve(cells.size());
    for (const auto& cell : cells) {
        Fnv1a f;
        for (const long long c : cell) f.add(static_cast<std::uint64_t>(c));
        keys.push_back(f.h);
    }
    return keys;
}

}  // namespace empcc::hyperplane
