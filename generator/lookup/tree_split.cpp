// The split of a cell: candidate planes (facets of the members), their estimated scores by
// hull points, the assignment of the straddling members (ball cap or LP), and the exact
// scores of the best few.
#include "lookup/tree_steps.hpp"

#include <algorithm>

namespace empcc::tree_steps {

// The plane with the smallest larger child (hull-point counts) that, with straddlers
// assigned by LP, leaves members on both sides and fewer than all on at least one: facets
// of a sample of R first (law boundaries only), then of all of R (one of them always
// separates two laws: a point of one region outside another violates one of the other's
// facets).
bool SplitChooser::choose(const Path& path, const Members& R, Split& best) const {
    const std::size_t sample = static_cast<std::size_t>(opt_.candidate_regions);
    for (const bool everything : {false, true}) {
        if (everything && R.size() <= sample) break;
        std::vector<Split> cands = candidates(path, R, everything ? R.size() : sample, !everything);
        std::stable_sort(cands.begin(), cands.end(), [](const Split& a, const Split& b) {
            return a.worst != b.worst ? a.worst < b.worst : a.straddling < b.straddling;
        });
        if (pick_exact(path, R, cands, best)) return true;
    }
    return false;
}

// The first exact_candidates planes of cands (in estimated order) that split are scored
// again after the assignment; the best of them in best (false if none splits).
bool SplitChooser::pick_exact(const Path& path, const Members& R, std::vector<Split>& cands, Split& best) const {
    int assigned = 0;
    std::size_t best_score = 0;
    for (Split& s : cands) {
        if (assigned == opt_.exact_candidates) break;
        if (!assign(path, R, s)) continue;
        const std::size_t exact = score(distinct_laws(s.left), distinct_laws(s.right));
        if (assigned++ == 0 || exact < best_score) {
            best_score = exact;
            best = std::move(s);
        }
    }
    return assigned > 0;
}

// The facets of `count` members spread over R (law boundaries only if asked) that cut the
// cell, each once (and none of the path's), classified by hull points.
std::vector<Split> SplitChooser::candidates(const Path& path, const Members& R, std::size_t count,
                                            bool law_boundaries_only) const {
    hyperplane::Index<char> seen(opt_.tol.plane_key, opt_.tol.plane_share);  // either orientation
    for (const Hyperplane& h : path) seen.add(h.a, h.b, 1);
    std::vector<Split> out;
    const std::size_t n = std::min(count, R.size());
    for (std::size_t k = 0; k < n; ++k) {
        const int region = R[k * R.size() / n].region;
        const LawRegion& r = g_.region(region);
        for (Eigen::Index i = 0; i < r.G.rows(); ++i) {
            if (law_boundaries_only && !g_.law_boundary(region, i)) continue;
            Split s;
            s.h = {r.G.row(i), r.w(i)};
            bool before = false;
            seen.on(s.h.a, s.h.b, [&](char, bool) { before = true; });
            if (before) continue;
            seen.add(s.h.a, s.h.b, 1);
            if (!cuts_the_cell(s.h, R)) continue;
            classify(R, s);
            out.push_back(std::move(s));
        }
    }
    return out;
}

// The inside points of R lie on both sides of h, beyond their keep margin: h surely cuts
// the cell.
bool SplitChooser::cuts_the_cell(const Hyperplane& h, const Members& R) const {
    bool below = false, above = false;
    for (const Member& m : R) {
        const double v = h.a.dot(m.inside) - h.b, margin = keep_above(m);
        below |= v < -margin;
        above |= v > margin;
    }
    return below && above;
}

// The members left of, right of and across s's plane by hull points (within tol.vertex),
// and the estimated score.
void SplitChooser::classify(const Members& R, Split& s) const {
    const double side_tol = opt_.tol.vertex;
    for (const Member& m : R) {
        const Eigen::RowVectorXd v = s.h.a * g_.hull(m.region);
        if (v.maxCoeff() <= s.h.b + side_tol)
            s.left.push_back(m);
        else if (v.minCoeff() >= s.h.b - side_tol)
            s.right.push_back(m);
        else
            s.both.push_back(m);
    }
    // The tree has to tell laws apart, not regions: count distinct laws on each side.
    s.worst = score(distinct_laws(s.left, &s.both), distinct_laws(s.right, &s.both));
    s.straddling = s.both.size();
}

// Distinct laws left and right: the larger (worst-case depth), plus the total weighted by
// split_weight (laws on both sides are duplicated further down).
std::size_t SplitChooser::score(std::size_t left, std::size_t right) const {
    return std::max(left, right) + static_cast<std::size_t>(opt_.split_weight * static_cast<double>(left + right));
}

std::size_t SplitChooser::distinct_laws(const Members& side, const Members* more) const {
    std::vector<int> l;
    for (const Member& m : side) l.push_back(g_.law_of(m));
    if (more)
        for (const Member& m : *more) l.push_back(g_.law_of(m));
    std::sort(l.begin(), l.end());
    return static_cast<std::size_t>(std::unique(l.begin(), l.end()) - l.begin());
}

// A member's part in a child cell is kept when thicker than this: keep_radius, or for a
// promoted thin part half its thickness in the cell, at least the radii's accuracy.
double SplitChooser::keep_above(const Member& m) const {
    return m.thin ? std::max(Tolerances::lp_accuracy, std::min(opt_.tol.keep_radius, m.radius / 2))
                  : opt_.tol.keep_radius;
}

// Straddlers go to each side where their part in the child cell is thicker than
// keep_above; false if a side ends up empty or both keep every member.
bool SplitChooser::assign(const Path& path, const Members& R, Split& s) const {
    Members left = s.left, right = s.right;
    const Hyperplane flipped{-s.h.a, -s.h.b};
    for (const Member& m : s.both) {
        assign_straddler(path, m, s.h, left, s.thin_left);
        assign_straddler(path, m, flipped, right, s.thin_right);
    }
    if (left.empty() || right.empty() || (left.size() == R.size() && right.size() == R.size())) {
        s.thin_left.clear();
        s.thin_right.clear();
        return false;
    }
    sort_by_region(left);
    sort_by_region(right);
    s.left = std::move(left);
    s.right = std::move(right);
    return true;
}

// m's part on the side h.a x <= h.b: a member of that side if thicker than keep_above, else a
// thin part there if it has an interior (parts without a law need no serving).
void SplitChooser::assign_straddler(const Path& path, const Member& m, const Hyperplane& h, Members& side,
                                    Thin& thin) const {
    Member part{m.region, Eigen::VectorXd(), 0, m.thin};
    if (!cap_ball(m, h, part))  // the member's ball says too little: one LP
        part.radius = g_.thickness(m.region, path, h, part.inside);
    if (part.radius > keep_above(m))
        side.push_back(std::move(part));
    else if (part.radius > 0 && g_.law_of(m) != g_.no_law())
        thin.push_back(m.region);
}

// The cap of m's ball on the side h.a x <= h.b, of depth t = radius - d (d: the centre's
// signed distance to the plane), holds a ball of radius t / 2: where that is thicker than
// tol.cap_min_radius (well above the LP radii's accuracy) it serves as the part's ball
// without an LP, which most straddlers would otherwise cost.
bool SplitChooser::cap_ball(const Member& m, const Hyperplane& h, Member& part) const {
    const double norm = h.a.norm();
    const double depth = m.radius - (h.a.dot(m.inside) - h.b) / norm;
    if (depth / 2 <= opt_.tol.cap_min_radius) return false;
    part.radius = std::min(depth, 2 * m.radius) / 2;
    part.inside = m.inside - h.a.transpose() * ((m.radius - part.radius) / norm);
    return true;
}

// Thin parts by hull points: a region across the plane goes to both sides (its part there
// is no thicker).
void SplitChooser::split_thin(const Thin& T, Split& s) const {
    const double side_tol = opt_.tol.vertex;
    for (const int t : T) {
        const Eigen::RowVectorXd v = s.h.a * g_.hull(t);
        if (v.minCoeff() < s.h.b + side_tol) s.thin_left.push_back(t);
        if (v.maxCoeff() > s.h.b - side_tol) s.thin_right.push_back(t);
    }
    std::sort(s.thin_left.begin(), s.thin_left.end());
    std::sort(s.thin_right.begin(), s.thin_right.end());
}

}  // namespace empcc::tree_steps
