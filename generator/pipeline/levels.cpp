#include "pipeline/levels.hpp"

#include <algorithm>
#include <map>

namespace empcc {

namespace {

Eigen::RowVectorXd insert_zero(const Eigen::RowVectorXd& v, int j) {
    Eigen::RowVectorXd out(v.size() + 1);
    out << v.head(j), 0.0, v.tail(v.size() - j);
    return out;
}

Eigen::VectorXd insert_entry(const Eigen::VectorXd& v, int j, double x) {
    Eigen::VectorXd out(v.size() + 1);
    out << v.head(j), x, v.tail(v.size() - j);
    return out;
}

// {G x <= w} of a level region times the slab [lo, hi] of coordinate j.
void lift_rows(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, int j, std::pair<double, double> slab,
               Eigen::MatrixXd& G_out, Eigen::VectorXd& w_out) {
    const Eigen::Index m = G.rows(), d = G.cols() + 1;
    G_out = Eigen::MatrixXd::Zero(m + 2, d);
    w_out.resize(m + 2);
    for (Eigen::Index i = 0; i < m; ++i) G_out.row(i) = insert_zero(G.row(i), j);
    w_out.head(m) = w;
    G_out(m, j) = 1;
    w_out(m) = slab.second;
    G_out(m + 1, j) = -1;
    w_out(m + 1) = -slab.first;
}

// The Chebyshev ball of a region times a slab: the level ball's centre at the slab's middle,
// its radius capped by half the slab's width.
void lift_ball(const Eigen::VectorXd& c, double r, int j, std::pair<double, double> slab, Eigen::VectorXd& c_out,
               double& r_out) {
    c_out = insert_entry(c, j, 0.5 * (slab.first + slab.second));
    r_out = std::min(r, 0.5 * (slab.second - slab.first));
}

}  // namespace

Partition lift_levels(const std::vector<Partition>& parts, const ReferenceLevels& levels, const ParamBox& box) {
    const int j = levels.index;
    Partition out;
    if (!parts.empty()) out.tolerances = parts.front().tolerances;
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const Partition& p = parts[i];
        const std::pair<double, double> slab = levels.slab(i, box);
        for (const CriticalRegion& r : p.regions) {
            CriticalRegion l;
            l.active = r.active;
            lift_rows(r.G, r.w, j, slab, l.G, l.w);
            l.source = r.source;
            l.source.push_back({FacetSource::Box, static_cast<std::uint16_t>(2 * j + 1)});
            l.source.push_back({FacetSource::Box, static_cast<std::uint16_t>(2 * j)});
            lift_ball(r.center, r.radius, j, slab, l.center, l.radius);
            l.K0 = insert_zero(r.K0, j);
            l.k0 = r.k0;
            out.regions.push_back(std::move(l));
        }
        out.fallback_solves += p.fallback_solves;
        out.rejected_candidates += p.rejected_candidates;
        out.infeasible_facets += p.infeasible_facets;
        out.duplicate_regions += p.duplicate_regions;
        out.overlapping_regions += p.overlapping_regions;
        out.frontier += p.frontier;
        out.seconds += p.seconds;
    }
    return out;
}

FirstMovePartition lift_levels(const std::vector<FirstMovePartition>& parts, const ReferenceLevels& levels,
                               const ParamBox& box) {
    const int j = levels.index;
    FirstMovePartition out;
    out.box = box;
    for (const FirstMovePartition& p : parts) out.law_tol = std::max(out.law_tol, p.law_tol);
    std::map<std::vector<long long>, int> ids;
    std::vector<std::vector<int>> law_of(parts.size());  // level law -> lifted law
    for (std::size_t i = 0; i < parts.size(); ++i) {
        for (const FirstMoveLaw& l : parts[i].laws) {
            FirstMoveLaw lifted{insert_zero(l.K0, j), l.k0, insert_entry(l.center, j, levels.values[i])};
            const auto [it, fresh] =
                ids.emplace(law_key(lifted.K0, lifted.k0, out.law_tol), static_cast<int>(out.laws.size()));
            if (fresh) out.laws.push_back(std::move(lifted));
            law_of[i].push_back(it->second);
        }
    }
    for (std::size_t i = 0; i < parts.size(); ++i) {
        const std::pair<double, double> slab = levels.slab(i, box);
        for (const LawRegion& r : parts[i].regions) {
            LawRegion l;
            lift_rows(r.G, r.w, j, slab, l.G, l.w);
            lift_ball(r.center, r.radius, j, slab, l.center, l.radius);
            l.law = r.law == parts[i].no_law() ? out.no_law() : law_of[i][static_cast<std::size_t>(r.law)];
            out.regions.push_back(std::move(l));
        }
    }
    return out;
}

}  // namespace empcc
