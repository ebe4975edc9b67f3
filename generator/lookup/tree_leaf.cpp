// Whether one law serves a cell: all members of one law; one unsaturated law whose clamp
// gives the saturated members' values (clipping); laws that agree over the members' parts;
// and the thin parts of the cell the chosen law must also serve.
#include "lookup/tree_steps.hpp"

#include <algorithm>
#include <cmath>

namespace empcc::tree_steps {

namespace {

// Cells of more members than this are not tried for agreeing laws (their LPs would cost more
// than splitting; the degenerate overlaps they are for come in small groups).
constexpr std::size_t agree_max_members = 32;

}  // namespace

LeafRules::LeafRules(const CellGeometry& g, const TreeOptions& opt)
    : g_(g), opt_(opt), law_tol_(g.partition().law_tol), zero_(Eigen::VectorXd::Zero(g.partition().box.lo.size())) {}

int LeafRules::leaf_law(const Path& path, const Members& R, Leaf& kind, double& gap) const {
    kind = Leaf::one_law;
    if (R.empty()) return g_.no_law();
    const int law = g_.law_of(R[0]);
    if (std::all_of(R.begin(), R.end(), [&](const Member& m) { return g_.law_of(m) == law; })) return law;
    kind = Leaf::clipped;
    if (const int clipped = clipped_law(path, R); clipped >= 0) return clipped;
    kind = Leaf::agreeing;
    return agreeing_law(path, R, gap);
}

// +1 / -1 if law l is u0 = u_max / u_min (K0 = 0), else 0.
int LeafRules::saturation(int l) const {
    const FirstMoveLaw& law = g_.law(l);
    if (law.K0.cwiseAbs().maxCoeff() > law_tol_) return 0;
    if (std::abs(law.k0 - opt_.u_max) <= law_tol_) return 1;
    if (std::abs(law.k0 - opt_.u_min) <= law_tol_) return -1;
    return 0;
}

// sat (L - bound_of(sat)) >= 0 on the points whose hull holds region r (L is affine: then
// on its part in any cell too), within the law tolerance; no LP.
bool LeafRules::beyond_at_hull(const FirstMoveLaw& L, int r, int sat) const {
    const Eigen::RowVectorXd at_hull = (L.K0 * g_.hull(r)).array() + (L.k0 - bound_of(sat));
    return (sat * at_hull.array()).minCoeff() >= -law_tol_;
}

// min sat (L - bound_of(sat)) >= 0 over region t's part in the cell, within the law
// tolerance (one LP, in theta - origin).
bool LeafRules::beyond_in_cell(const FirstMoveLaw& L, int t, const Path& path, const Eigen::VectorXd& origin,
                               int sat) const {
    const lp::Result r = g_.maximize_in_cell(t, path, -sat * L.K0.transpose(), origin);
    return r.status == lp::Status::Optimal && -r.value + sat * (L.at(origin) - bound_of(sat)) >= -law_tol_;
}

// The one unsaturated law of R (-1 if there are several, none, or a piece without a law).
int LeafRules::free_law_of(const Members& R) const {
    int free_law = -1;
    for (const Member& m : R) {
        const int l = g_.law_of(m);
        if (l == g_.no_law()) return -1;  // no law serves where the QP is infeasible
        if (saturation(l) != 0) continue;
        if (free_law >= 0 && l != free_law) return -1;
        free_law = l;
    }
    return free_law;
}

// The runtime clamps u0 to [u_min, u_max], so one unsaturated law l serves a cell whose
// other regions are saturated if l, clamped, gives their value on their part of the cell:
// l >= u_max (or <= u_min) there, within the law tolerance (one LP per saturated region;
// Kvasnica and Fikar's clipping). Returns l, or -1.
int LeafRules::clipped_law(const Path& path, const Members& R) const {
    const int free_law = free_law_of(R);
    if (free_law < 0) return -1;
    const FirstMoveLaw& law = g_.law(free_law);
    for (const Member& m : R) {
        const int sat = saturation(g_.law_of(m));
        if (sat == 0) continue;
        const double bound = bound_of(sat);
        if (beyond_at_hull(law, m.region, sat)) continue;
        // The worst of sat * (l - bound) over the region's part in the cell.
        const lp::Result res = g_.maximize_in_cell(m.region, path, -sat * law.K0.transpose(), zero_);
        if (res.status == lp::Status::Infeasible) continue;
        if (res.status != lp::Status::Optimal || -res.value + sat * (law.k0 - bound) < -law_tol_) return -1;
    }
    return free_law;
}

// Degenerate partitions describe one optimiser by several overlapping regions (bases of
// one degenerate active set: the certificate's same-optimiser overlaps) whose first-move
// laws differ in their coefficients by more than law_tol yet agree in value where they
// overlap; no plane tells them apart (a forced leaf otherwise). A cell is a leaf of law l
// when every other law in it is within agree_tol of l over its region's part in the cell.
// The laws of the two thickest members are tried. Returns l, or -1.
int LeafRules::agreeing_law(const Path& path, const Members& R, double& gap) const {
    if (opt_.agree_tol <= 0 || R.size() > agree_max_members) return -1;
    std::vector<std::pair<double, int>> thickest;  // (radius, law), one per law
    for (const Member& m : R) {
        if (g_.law_of(m) == g_.no_law()) return -1;
        auto it =
            std::find_if(thickest.begin(), thickest.end(), [&](const auto& t) { return t.second == g_.law_of(m); });
        if (it == thickest.end())
            thickest.emplace_back(m.radius, g_.law_of(m));
        else
            it->first = std::max(it->first, m.radius);
    }
    std::stable_sort(thickest.begin(), thickest.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (std::size_t c = 0; c < std::min<std::size_t>(2, thickest.size()); ++c) {
        gap = 0;
        if (serves_all(thickest[c].second, path, R, gap)) return thickest[c].second;
    }
    return -1;
}

// |law l - law of m| <= agree_tol over m's part in the cell for every m of R: at the ball
// centres first (a necessary condition, no LP), then member by member. The largest
// difference certified in gap (0 for members of law l).
bool LeafRules::serves_all(int l, const Path& path, const Members& R, double& gap) const {
    const FirstMoveLaw& L = g_.law(l);
    for (const Member& m : R)
        if (g_.law_of(m) != l && std::abs(g_.difference(L, m.region).at(m.inside)) > opt_.agree_tol) return false;
    for (const Member& m : R) {
        if (g_.law_of(m) == l) continue;
        double worst = 0;
        if (!serves_member(L, path, m, worst)) return false;
        gap = std::max(gap, worst);
    }
    return true;
}

// |L - law of m| <= agree_tol over m's part in the cell: over its hull points (sufficient),
// else by two LPs; the largest difference in worst (0 if the part is gone).
bool LeafRules::serves_member(const FirstMoveLaw& L, const Path& path, const Member& m, double& worst) const {
    const FirstMoveLaw d = g_.difference(L, m.region);
    const Eigen::RowVectorXd at_hull = (d.K0 * g_.hull(m.region)).array() + d.k0;
    worst = at_hull.cwiseAbs().maxCoeff();
    if (worst <= opt_.agree_tol) return true;
    // In y = theta - m.inside the LPs' values are d's variation over the part, small where
    // the laws agree: their accuracy (relative to the value) is then absolute, where K0 theta
    // itself may be ~1e5 in slivers.
    const lp::Result hi = g_.maximize_in_cell(m.region, path, d.K0.transpose(), m.inside);
    const lp::Result lo = g_.maximize_in_cell(m.region, path, -d.K0.transpose(), m.inside);
    if (hi.status == lp::Status::Infeasible || lo.status == lp::Status::Infeasible) {
        worst = 0;
        return true;
    }
    if (hi.status != lp::Status::Optimal || lo.status != lp::Status::Optimal) return false;
    const double at = d.at(m.inside);
    worst = std::max(std::abs(at + hi.value), std::abs(at - lo.value));
    return worst <= opt_.agree_tol;
}

// The thin parts of T (other laws than l) that law l, clamped, does not serve within
// thin_tol, as members (their ball in the cell); those thinner than the radii's accuracy
// are left out (nothing finer can be split), and removed from T with the returned ones.
// Nothing with thin_tol = 0.
Members LeafRules::unserved(int l, const Path& path, Thin& T) const {
    Members out;
    if (opt_.thin_tol <= 0) return out;
    Thin keep;
    for (const int t : T) {
        if (g_.law_of(t) == l || serves_part(l, t, path)) {
            keep.push_back(t);
            continue;
        }
        Member m{t, Eigen::VectorXd(), 0, true};
        m.radius = g_.thickness(t, path, std::nullopt, m.inside);
        if (m.radius > Tolerances::lp_accuracy) out.push_back(std::move(m));
    }
    T = std::move(keep);
    return out;
}

// |clamp(law l) - clamp(law of region t)| <= thin_tol over t's part in the cell (the law of
// infeasibility, l = no_law, serves no part): by t's hull points first, then by LP.
bool LeafRules::serves_part(int l, int t, const Path& path) const {
    if (l == g_.no_law()) return false;
    const FirstMoveLaw& A = g_.law(l);
    const FirstMoveLaw& B = g_.law(g_.law_of(t));
    return serves_at_hull(A, B, t) || serves_by_lp(A, B, t, path);
}

// By t's hull points: sufficient for the affine difference, and for both laws beyond one
// bound.
bool LeafRules::serves_at_hull(const FirstMoveLaw& A, const FirstMoveLaw& B, int t) const {
    const FirstMoveLaw d = g_.difference(A, t);
    if (((d.K0 * g_.hull(t)).array() + d.k0).abs().maxCoeff() <= opt_.thin_tol) return true;
    for (const int sat : {1, -1})
        if (std::isfinite(bound_of(sat)) && beyond_at_hull(A, t, sat) && beyond_at_hull(B, t, sat)) return true;
    return false;
}

// By LPs in y = theta - (t's centre), as in serves_member. Thin parts are often gone from
// the cell (split_thin keeps them on both sides of planes across their regions): GLPK's word
// for that is enough, a part it cannot find is at most ~1e-10 thick.
bool LeafRules::serves_by_lp(const FirstMoveLaw& A, const FirstMoveLaw& B, int t, const Path& path) const {
    const FirstMoveLaw d = g_.difference(A, t);
    const Eigen::VectorXd& c = g_.region(t).center;
    const lp::Result hi = g_.maximize_in_cell(t, path, d.K0.transpose(), c, true);
    if (hi.status == lp::Status::Infeasible) return true;  // no part here
    const lp::Result lo = g_.maximize_in_cell(t, path, -d.K0.transpose(), c);
    if (hi.status != lp::Status::Optimal || lo.status != lp::Status::Optimal) return false;
    if (std::max(std::abs(d.at(c) + hi.value), std::abs(d.at(c) - lo.value)) <= opt_.thin_tol) return true;
    for (const int sat : {1, -1})  // both laws beyond one bound over the part
        if (std::isfinite(bound_of(sat)) && beyond_in_cell(A, t, path, c, sat) && beyond_in_cell(B, t, path, c, sat))
            return true;
    return false;
}

// No plane leaves regions on both sides: the regions' parts outside each other are
// thinner than keep_radius here (overlaps at the rounding scale of shared facets). The law
// of the region with the thickest part in the cell serves it; counted in the stats.
int LeafRules::forced_leaf(const Path& path, const Members& R) const {
    int best = g_.law_of(R[0]);
    double radius = -1;
    for (const Member& m : R) {
        Eigen::VectorXd c;
        const double r = g_.thickness(m.region, path, std::nullopt, c);
        if (r > radius) {
            radius = r;
            best = g_.law_of(m);
        }
    }
    return PointLocationTree::leaf_code(best);
}

}  // namespace empcc::tree_steps
