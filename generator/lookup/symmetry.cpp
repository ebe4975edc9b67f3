#include "lookup/symmetry.hpp"

#include "numerics/polytope.hpp"

#include <algorithm>

namespace empcc {

namespace {

// Row i of the constraints as (A_i, b_i, S_i), or mirrored as (-A_i, b_i, -S_i).
std::vector<double> constraint_row(const MpQP& qp, Eigen::Index i, double sign) {
    std::vector<double> row;
    row.reserve(static_cast<std::size_t>(qp.A.cols() + 1 + qp.S.cols()));
    for (Eigen::Index j = 0; j < qp.A.cols(); ++j) row.push_back(sign * qp.A(i, j));
    row.push_back(qp.b(i));
    for (Eigen::Index j = 0; j < qp.S.cols(); ++j) row.push_back(sign * qp.S(i, j));
    return row;
}

}  // namespace

bool is_odd(const MpQP& qp) {
    if ((qp.f.array() != 0).any() || (qp.theta_box.lo.array() != -qp.theta_box.hi.array()).any()) return false;
    std::vector<std::vector<double>> rows, mirrored;
    for (Eigen::Index i = 0; i < qp.A.rows(); ++i) {
        rows.push_back(constraint_row(qp, i, 1));
        mirrored.push_back(constraint_row(qp, i, -1));
    }
    // Lexicographic order of doubles; -0 and 0 compare equal both here and in ==.
    std::sort(rows.begin(), rows.end());
    std::sort(mirrored.begin(), mirrored.end());
    return rows == mirrored;
}

bool is_odd(const ReferenceLevels& levels) {
    const std::vector<double>& v = levels.values;
    for (std::size_t i = 0; i < v.size(); ++i)
        if (v[i] != -v[v.size() - 1 - i]) return false;
    return true;
}

int mirror_axis(const FirstMovePartition& fm) {
    const Eigen::Index d = fm.box.lo.size();
    const lp::Bounds bounds = poly::lp_bounds(fm.box.lo, fm.box.hi);
    std::vector<std::size_t> crossing(static_cast<std::size_t>(d), 0);
    for (const LawRegion& r : fm.regions) {
        const poly::BoundingBox bb = poly::bounding_box(r.G, r.w, bounds);
        for (Eigen::Index j = 0; j < d; ++j)
            crossing[static_cast<std::size_t>(j)] += !bb.valid || (bb.lo(j) < 0 && bb.hi(j) > 0);
    }
    return static_cast<int>(std::min_element(crossing.begin(), crossing.end()) - crossing.begin());
}

FirstMovePartition half_partition(const FirstMovePartition& fm, int axis, const Tolerances& tol) {
    FirstMovePartition half;
    half.box = fm.box;
    half.box.lo(axis) = 0;
    half.law_tol = fm.law_tol;
    const lp::Bounds bounds = poly::lp_bounds(fm.box.lo, fm.box.hi);
    std::vector<LawRegion> kept;
    for (LawRegion r : fm.regions)
        if (clip_to_box(r, half.box, bounds, tol)) kept.push_back(std::move(r));
    // Laws renumbered in order; the no-law pieces get the new no_law().
    std::vector<int> id(fm.laws.size() + 1, -1);
    std::vector<double> radius;
    for (const LawRegion& r : kept) {
        if (r.law == fm.no_law() || id[static_cast<std::size_t>(r.law)] >= 0) continue;
        id[static_cast<std::size_t>(r.law)] = static_cast<int>(half.laws.size());
        half.laws.push_back(fm.laws[static_cast<std::size_t>(r.law)]);
        radius.push_back(-1);
    }
    id[fm.laws.size()] = half.no_law();
    for (LawRegion& r : kept) {
        r.law = id[static_cast<std::size_t>(r.law)];
        if (r.law == half.no_law()) continue;
        const std::size_t l = static_cast<std::size_t>(r.law);
        if (r.radius > radius[l]) {
            radius[l] = r.radius;
            half.laws[l].center = r.center;
        }
    }
    half.regions = std::move(kept);
    return half;
}

}  // namespace empcc
