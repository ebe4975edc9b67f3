#include "lookup/merge.hpp"

#include "core/hash.hpp"
#include "numerics/lp.hpp"
#include "core/parallel.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

namespace empcc {

namespace {

// (K0, k0) on a grid of law_tol: equal keys, one law.
std::vector<long long> law_key(const CriticalRegion& r, double tol) {
    std::vector<long long> key;
    for (Eigen::Index i = 0; i < r.K0.size(); ++i) key.push_back(std::llround(r.K0(i) / tol));
    key.push_back(std::llround(r.k0 / tol));
    return key;
}

// {G x <= w} as r's polytope: its Chebyshev centre and radius, and the rows that are facets.
// False (r's rows untouched) if it is thinner than MpqpOptions::min_radius.
bool set_polytope(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& bounds, LawRegion& r) {
    r.radius = poly::chebyshev(G, w, bounds, r.center);
    if (r.radius <= 1e-12) return false;
    const std::vector<int> f = poly::facets(G, w, bounds, r.center);
    r.G.resize(static_cast<Eigen::Index>(f.size()), G.cols());
    r.w.resize(r.G.rows());
    for (std::size_t i = 0; i < f.size(); ++i) {
        r.G.row(static_cast<Eigen::Index>(i)) = G.row(f[i]);
        r.w(static_cast<Eigen::Index>(i)) = w(f[i]);
    }
    return true;
}

// r n box, facets only. A sliver's rows may miss the box faces (at c = 50 in 5 blocks 16 of
// 35,814 regions reach up to 2.4 outside the box), and envelopes merged from them reach
// further. Regions whose bounding box (by LP, within the widened LP bounds) lies in the box
// are kept as they are (vertices would not do: such a region may be unbounded); false if
// nothing of r with an interior lies in the box.
bool clip_to_box(LawRegion& r, const ParamBox& box, const lp::Bounds& bounds) {
    const poly::BoundingBox bb = poly::bounding_box(r.G, r.w, bounds);
    const double slack = 1e-9 + poly::close_call;  // bounding_box widens by close_call
    if (bb.valid && (bb.lo - box.lo).minCoeff() >= -slack && (box.hi - bb.hi).minCoeff() >= -slack) return true;
    const Eigen::Index m = r.G.rows(), d = r.G.cols();
    Eigen::MatrixXd G(m + 2 * d, d);
    Eigen::VectorXd w(G.rows());
    G << r.G, Eigen::MatrixXd::Identity(d, d), -Eigen::MatrixXd::Identity(d, d);
    w << r.w, box.hi, -box.lo;
    return set_polytope(G, w, bounds, r);
}

}  // namespace

FirstMovePartition first_move_partition(const Partition& part, const MpQP& qp) {
    FirstMovePartition out;
    out.box = qp.theta_box;
    double scale = 1;
    for (const CriticalRegion& r : part.regions) scale = std::max({scale, std::abs(r.k0), r.K0.cwiseAbs().maxCoeff()});
    out.law_tol = 1e-9 * scale;
    const lp::Bounds bounds = poly::lp_bounds(qp.theta_box.lo, qp.theta_box.hi);
    std::map<std::vector<long long>, int> ids;
    std::vector<double> radius;  // of the region each law's centre comes from
    for (const CriticalRegion& r : part.regions) {
        const auto [it, fresh] = ids.emplace(law_key(r, out.law_tol), static_cast<int>(out.laws.size()));
        if (fresh) {
            out.laws.push_back({r.K0, r.k0, r.center});
            radius.push_back(r.radius);
        } else if (r.radius > radius[static_cast<std::size_t>(it->second)]) {
            out.laws[static_cast<std::size_t>(it->second)].center = r.center;
            radius[static_cast<std::size_t>(it->second)] = r.radius;
        }
        LawRegion region{r.G, r.w, r.center, r.radius, it->second};
        if (clip_to_box(region, qp.theta_box, bounds)) out.regions.push_back(std::move(region));
    }
    const Halfspaces K = feasible_set_facets(qp, part);
    const Eigen::Index d = K.G.cols();
    for (Eigen::Index j = 0; j < K.G.rows(); ++j) {
        Eigen::MatrixXd G(j + 1 + 2 * d, d);  // rows i < j of K, row j reversed, the box
        Eigen::VectorXd w(G.rows());
        G << K.G.topRows(j), -K.G.row(j), Eigen::MatrixXd::Identity(d, d), -Eigen::MatrixXd::Identity(d, d);
        w << K.w.head(j), -K.w(j), qp.theta_box.hi, -qp.theta_box.lo;
        LawRegion piece;
        if (!set_polytope(G, w, bounds, piece)) continue;  // the earlier pieces cover this one
        piece.law = out.no_law();
        out.regions.push_back(std::move(piece));
    }
    return out;
}

namespace {

constexpr double hyperplane_quantum = 1e-7;  // facet keys: neighbours' shared rows agree to ~1e-10
// Vertices for the cheap refusal of a merge (Merger::clearly_not_convex), pulled into their
// region (see Merger::points_inside); a midpoint outside both regions by reject_margin (1000
// times MergeOptions::tol) is outside the union whatever the LPs' tolerance.
constexpr double vertex_tol = 1e-9;
constexpr std::size_t max_vertex_subsets = 20'000;
constexpr double reject_margin = 1e-6;
constexpr Eigen::Index max_vertex_pairs = 4096;

// Pairs of regions of one law with facets on one hyperplane facing each other.
std::vector<std::set<int>> neighbours(const std::vector<const LawRegion*>& group) {
    std::unordered_map<std::uint64_t, std::vector<std::pair<int, int>>> by_plane;  // -> (region, side)
    for (std::size_t r = 0; r < group.size(); ++r) {
        const LawRegion& reg = *group[r];
        for (Eigen::Index i = 0; i < reg.G.rows(); ++i) {
            int side = 0;
            const std::uint64_t key = poly::hyperplane_key(reg.G.row(i), reg.w(i), hyperplane_quantum, side);
            by_plane[key].emplace_back(static_cast<int>(r), side);
        }
    }
    std::vector<std::set<int>> adj(group.size());
    for (const auto& [key, list] : by_plane)
        for (const auto& [a, sa] : list)
            for (const auto& [b, sb] : list)
                if (sa > 0 && sb < 0 && a != b) {
                    adj[static_cast<std::size_t>(a)].insert(b);
                    adj[static_cast<std::size_t>(b)].insert(a);
                }
    return adj;
}

class Merger {
public:
    Merger(const ParamBox& box, const MergeOptions& opt)
        : bounds_(poly::lp_bounds(box.lo, box.hi)), tol_(opt.tol), quick_refusal_(opt.quick_refusal) {}

    // Points of r near its vertices (0 columns where there are too many subsystems to
    // enumerate). A computed vertex meets r's rows within vertex_tol, which in a sliver (radius
    // 1e-12) can be 1e-4 away from r: each is moved towards the centre until every row holds
    // (c = 5: 24 of 196,135 neighbour pairs were refused with the raw vertices that the LPs
    // merge, none with these).
    static Eigen::MatrixXd points_inside(const LawRegion& r) {
        Eigen::MatrixXd V;
        if (!poly::vertices(r.G, r.w, vertex_tol, max_vertex_subsets, V)) V.resize(r.G.cols(), 0);
        const Eigen::VectorXd at_centre = r.G * r.center - r.w;
        Eigen::Index kept = 0;
        for (Eigen::Index c = 0; c < V.cols(); ++c) {
            const Eigen::VectorXd at_v = r.G * V.col(c) - r.w;
            double t = 0;  // the residuals are affine along the segment to the centre
            bool reachable = true;
            for (Eigen::Index i = 0; i < at_v.size() && reachable; ++i)
                if (at_v(i) > 0) {
                    reachable = at_centre(i) < 0;
                    if (reachable) t = std::max(t, at_v(i) / (at_v(i) - at_centre(i)));
                }
            if (!reachable) continue;
            for (const double s : {t, std::min(1.0, 2 * t)}) {  // 2 t: if rounding left a row above 0
                const Eigen::VectorXd p = V.col(c) + s * (r.center - V.col(c));
                if ((r.G * p - r.w).maxCoeff() <= 0) {
                    V.col(kept++) = p;
                    break;
                }
            }
        }
        V.conservativeResize(Eigen::NoChange, kept);
        return V;
    }

    // env(P, Q) if it equals P u Q (then true and E is it, facets only). VP, VQ: points_inside.
    bool convex_union(const LawRegion& P, const Eigen::MatrixXd& VP, const LawRegion& Q, const Eigen::MatrixXd& VQ,
                      LawRegion& E) const {
        if (quick_refusal_ && clearly_not_convex(P, VP, Q, VQ)) return false;
        std::vector<int> P_out, Q_out;
        Eigen::MatrixXd G(P.G.rows() + Q.G.rows(), P.G.cols());
        Eigen::VectorXd w(G.rows());
        Eigen::Index n = 0;
        auto envelope_rows = [&](const LawRegion& A, const LawRegion& B, std::vector<int>& out) {
            for (Eigen::Index i = 0; i < A.G.rows(); ++i)
                if (holds_over(B.G, B.w, A.G.row(i), A.w(i))) {
                    G.row(n) = A.G.row(i);
                    w(n++) = A.w(i);
                } else {
                    out.push_back(static_cast<int>(i));
                }
        };
        envelope_rows(P, Q, P_out);
        envelope_rows(Q, P, Q_out);
        G.conservativeResize(n, Eigen::NoChange);
        w.conservativeResize(n);
        // env \ P is covered by the pieces env n {a x >= b} for the rows of P that env lacks;
        // each must lie in Q.
        Eigen::MatrixXd Gc(n + 1, G.cols());
        Eigen::VectorXd wc(n + 1);
        Gc.topRows(n) = G;
        wc.head(n) = w;
        for (int i : P_out) {
            Gc.row(n) = -P.G.row(i);
            wc(n) = -P.w(i);
            for (Eigen::Index j = 0; j < Q.G.rows(); ++j)
                if (!holds_over(Gc, wc, Q.G.row(j), Q.w(j))) return false;
        }
        E.law = P.law;
        return set_polytope(G, w, bounds_, E);  // P u Q holds both balls: thicker than min_radius
    }

private:
    // A midpoint of a point of P and a point of Q (near vertices; or a centre and such a
    // point, where there are many) clearly outside both: P u Q is not convex. Most neighbour pairs fail this way;
    // deciding them without the envelope's LPs (one per row of P and Q) is what makes merging
    // fast. Only refuses: a merge is still decided by the LPs.
    bool clearly_not_convex(const LawRegion& P, const Eigen::MatrixXd& VP, const LawRegion& Q,
                            const Eigen::MatrixXd& VQ) const {
        const auto outside_both = [&](const Eigen::VectorXd& x) {
            return (P.G * x - P.w).maxCoeff() > reject_margin && (Q.G * x - Q.w).maxCoeff() > reject_margin;
        };
        if (VP.cols() * VQ.cols() <= max_vertex_pairs) {
            for (Eigen::Index i = 0; i < VP.cols(); ++i)
                for (Eigen::Index j = 0; j < VQ.cols(); ++j)
                    if (outside_both((VP.col(i) + VQ.col(j)) / 2)) return true;
            return false;
        }
        for (Eigen::Index j = 0; j < VQ.cols(); ++j)
            if (outside_both((P.center + VQ.col(j)) / 2)) return true;
        for (Eigen::Index i = 0; i < VP.cols(); ++i)
            if (outside_both((VP.col(i) + Q.center) / 2)) return true;
        return false;
    }

    // g x <= h + tol on all of {G x <= w} (also when that set is empty).
    bool holds_over(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const Eigen::RowVectorXd& g, double h) const {
        const lp::Result r = lp::maximize_near(G, w, poly::all_rows(G.rows()), g.transpose(), bounds_, h + tol_,
                                               poly::close_call);
        if (r.status == lp::Status::Infeasible) return true;
        return r.status == lp::Status::Optimal && r.value <= h + tol_;
    }

    lp::Bounds bounds_;
    double tol_;
    bool quick_refusal_;
};

struct GroupResult {
    std::vector<LawRegion> regions;
    std::size_t pairs = 0, merges = 0;
};

GroupResult merge_group(const Merger& merger, const std::vector<const LawRegion*>& group) {
    std::vector<LawRegion> cur;
    for (const LawRegion* r : group) cur.push_back(*r);
    std::vector<std::set<int>> adj = neighbours(group);
    std::vector<Eigen::MatrixXd> V(cur.size());  // Merger::points_inside, computed when first needed
    std::vector<char> have_V(cur.size(), 0);
    const auto vertices_of = [&](std::size_t i) -> const Eigen::MatrixXd& {
        if (!have_V[i]) V[i] = Merger::points_inside(cur[i]);
        have_V[i] = 1;
        return V[i];
    };
    std::vector<char> alive(cur.size(), 1);
    GroupResult res;
    for (std::size_t i = 0; i < cur.size(); ++i) {
        for (bool merged = alive[i]; merged;) {
            merged = false;
            for (int j : adj[i]) {
                if (!alive[static_cast<std::size_t>(j)]) continue;
                ++res.pairs;
                LawRegion E;
                if (!merger.convex_union(cur[i], vertices_of(i), cur[static_cast<std::size_t>(j)],
                                         vertices_of(static_cast<std::size_t>(j)), E))
                    continue;
                ++res.merges;
                cur[i] = std::move(E);
                have_V[i] = 0;
                alive[static_cast<std::size_t>(j)] = 0;
                std::set<int> moved = std::move(adj[static_cast<std::size_t>(j)]);
                for (int k : moved) {
                    adj[static_cast<std::size_t>(k)].erase(j);
                    if (k != static_cast<int>(i)) {
                        adj[static_cast<std::size_t>(k)].insert(static_cast<int>(i));
                        adj[i].insert(k);
                    }
                }
                adj[i].erase(j);
                merged = true;
                break;
            }
        }
    }
    for (std::size_t i = 0; i < cur.size(); ++i)
        if (alive[i]) res.regions.push_back(std::move(cur[i]));
    return res;
}

}  // namespace

FirstMovePartition merge_regions(const FirstMovePartition& in, const MergeOptions& opt, MergeStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::vector<const LawRegion*>> groups(in.laws.size() + 1);  // + the pieces without a law
    for (const LawRegion& r : in.regions) groups[static_cast<std::size_t>(r.law)].push_back(&r);
    std::vector<std::size_t> order(groups.size());  // largest groups first: the threads finish together
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return groups[a].size() > groups[b].size(); });
    const Merger merger(in.box, opt);
    std::vector<GroupResult> results(groups.size());
    parallel(opt.threads, order.size(), [&](std::size_t i) { results[order[i]] = merge_group(merger, groups[order[i]]); });

    FirstMovePartition out;
    out.box = in.box;
    out.laws = in.laws;
    out.law_tol = in.law_tol;
    MergeStats s;
    s.before = in.regions.size();
    for (GroupResult& g : results) {
        s.pairs_tested += g.pairs;
        s.merges += g.merges;
        for (LawRegion& r : g.regions) out.regions.push_back(std::move(r));
    }
    s.after = out.regions.size();
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = s;
    return out;
}

}  // namespace empcc
