#include "core/sampling.hpp"

namespace empcc {

std::uint64_t SplitMix64::next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

double SplitMix64::uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

std::vector<Eigen::VectorXd> random_points(const ParamBox& box, std::size_t n, std::uint64_t seed) {
    SplitMix64 rng(seed);
    std::vector<Eigen::VectorXd> points(n, Eigen::VectorXd(box.lo.size()));
    for (Eigen::VectorXd& th : points)
        for (Eigen::Index i = 0; i < th.size(); ++i) th(i) = box.lo(i) + rng.uniform() * (box.hi(i) - box.lo(i));
    return points;
}

}  // namespace empcc
