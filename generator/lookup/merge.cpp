#include "lookup/merge.hpp"

#include "core/hash.hpp"
#include "core/parallel.hpp"
#include "numerics/hyperplane.hpp"
#include "numerics/lp.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <unordered_map>

namespace empcc {

std::vector<long long> law_key(const Eigen::RowVectorXd& K0, double k0, double tol) {
    std::vector<long long> key;
    for (Eigen::Index i = 0; i < K0.size(); ++i) key.push_back(std::llround(K0(i) / tol));
    key.push_back(std::llround(k0 / tol));
    return key;
}

namespace {

// {G x <= w} as r's polytope: its Chebyshev centre and radius, and the rows that are facets.
// False (r's rows untouched) if it is not thicker than min_radius.
bool set_polytope(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& bounds, double min_radius,
                  LawRegion& r) {
    r.radius = poly::chebyshev(G, w, bounds, r.center);
    if (r.radius <= min_radius) return false;
    const std::vector<int> f = poly::facets(G, w, bounds, r.center);
    r.G.resize(static_cast<Eigen::Index>(f.size()), G.cols());
    r.w.resize(r.G.rows());
    for (std::size_t i = 0; i < f.size(); ++i) {
        r.G.row(static_cast<Eigen::Index>(i)) = G.row(f[i]);
        r.w(static_cast<Eigen::Index>(i)) = w(f[i]);
    }
    return true;
}

}  // namespace

// A sliver's rows may miss the box faces by whole theta units, and envelopes merged from them
// reach further. Regions whose bounding box (by LP, within the widened LP bounds) lies in the
// box are kept as they are (vertices would not do: such a region may be unbounded).
bool clip_to_box(LawRegion& r, const ParamBox& box, const lp::Bounds& bounds, const Tolerances& tol) {
    const poly::BoundingBox bb = poly::bounding_box(r.G, r.w, bounds);
    const double slack = tol.merge + Tolerances::lp_close_call;  // bounding_box widens by close_call
    if (bb.valid && (bb.lo - box.lo).minCoeff() >= -slack && (box.hi - bb.hi).minCoeff() >= -slack) return true;
    const Eigen::Index m = r.G.rows(), d = r.G.cols();
    Eigen::MatrixXd G(m + 2 * d, d);
    Eigen::VectorXd w(G.rows());
    G << r.G, Eigen::MatrixXd::Identity(d, d), -Eigen::MatrixXd::Identity(d, d);
    w << r.w, box.hi, -box.lo;
    return set_polytope(G, w, bounds, tol.min_radius, r);
}

namespace {

// The distinct laws of the regions in order of first appearance, each centred in its largest
// region, and every region (clipped to the box) with its law.
void identify_laws(const Partition& part, const MpQP& qp, const lp::Bounds& bounds, const Tolerances& tol,
                   FirstMovePartition& out) {
    std::map<std::vector<long long>, int> ids;
    std::vector<double> radius;  // of the region each law's centre comes from
    for (const CriticalRegion& r : part.regions) {
        const auto [it, fresh] = ids.emplace(law_key(r.K0, r.k0, out.law_tol), static_cast<int>(out.laws.size()));
        const std::size_t law = static_cast<std::size_t>(it->second);
        if (fresh) {
            out.laws.push_back({r.K0, r.k0, r.center});
            radius.push_back(r.radius);
        } else if (r.radius > radius[law]) {
            out.laws[law].center = r.center;
            radius[law] = r.radius;
        }
        LawRegion region{r.G, r.w, r.center, r.radius, it->second};
        if (clip_to_box(region, qp.theta_box, bounds, tol)) out.regions.push_back(std::move(region));
    }
}

// The box outside the feasible set K as pieces without a law: box n {g_j theta >= w_j} n
// {g_i theta <= w_i, i < j}.
void add_infeasible_pieces(const Partition& part, const MpQP& qp, const lp::Bounds& bounds, double min_radius,
                           int threads, FirstMovePartition& out) {
    const Halfspaces K = feasible_set_facets(qp, part, threads);
    const Eigen::Index d = K.G.cols();
    for (Eigen::Index j = 0; j < K.G.rows(); ++j) {
        Eigen::MatrixXd G(j + 1 + 2 * d, d);  // rows i < j of K, row j reversed, the box
        Eigen::VectorXd w(G.rows());
        G << K.G.topRows(j), -K.G.row(j), Eigen::MatrixXd::Identity(d, d), -Eigen::MatrixXd::Identity(d, d);
        w << K.w.head(j), -K.w(j), qp.theta_box.hi, -qp.theta_box.lo;
        LawRegion piece;
        if (!set_polytope(G, w, bounds, min_radius, piece)) continue;  // the earlier pieces cover this one
        piece.law = out.no_law();
        out.regions.push_back(std::move(piece));
    }
}

}  // namespace

FirstMovePartition first_move_partition(const Partition& part, const MpQP& qp, const Tolerances& tol, int threads) {
    FirstMovePartition out;
    out.box = qp.theta_box;
    double scale = 1;
    for (const CriticalRegion& r : part.regions) scale = std::max({scale, std::abs(r.k0), r.K0.cwiseAbs().maxCoeff()});
    out.law_tol = tol.law_identity * scale;
    const lp::Bounds bounds = poly::lp_bounds(qp.theta_box.lo, qp.theta_box.hi);
    identify_laws(part, qp, bounds, tol, out);
    add_infeasible_pieces(part, qp, bounds, tol.min_radius, threads, out);
    return out;
}

namespace {

// Above this many vertex pairs the quick refusal tests only centre-vertex midpoints (a cost
// bound, not a tolerance).
constexpr Eigen::Index max_vertex_pairs = 4096;

// Pairs of regions of one law with facets on one hyperplane (within same_plane) facing each
// other.
std::vector<std::set<int>> neighbours(const std::vector<const LawRegion*>& group, const Tolerances& tol) {
    hyperplane::Index<int> facets(tol.plane_key, tol.same_plane);
    for (std::size_t r = 0; r < group.size(); ++r)
        for (Eigen::Index i = 0; i < group[r]->G.rows(); ++i)
            facets.add(group[r]->G.row(i), group[r]->w(i), static_cast<int>(r));
    std::vector<std::set<int>> adj(group.size());
    for (std::size_t r = 0; r < group.size(); ++r)
        for (Eigen::Index i = 0; i < group[r]->G.rows(); ++i)
            facets.on(group[r]->G.row(i), group[r]->w(i), [&](int q, bool same_side) {
                if (!same_side && q != static_cast<int>(r)) {
                    adj[r].insert(q);
                    adj[static_cast<std::size_t>(q)].insert(static_cast<int>(r));
                }
            });
    return adj;
}

// The point of the segment from v to r's centre nearest v where every row of r holds (the
// residuals are affine along it), or twice that far if rounding left a row above 0; false if
// none of the two holds (or a violated row is not slack at the centre).
bool pull_inside(const LawRegion& r, const Eigen::VectorXd& at_centre, const Eigen::VectorXd& v, Eigen::VectorXd& p) {
    const Eigen::VectorXd at_v = r.G * v - r.w;
    double t = 0;
    for (Eigen::Index i = 0; i < at_v.size(); ++i)
        if (at_v(i) > 0) {
            if (at_centre(i) >= 0) return false;
            t = std::max(t, at_v(i) / (at_v(i) - at_centre(i)));
        }
    for (const double s : {t, std::min(1.0, 2 * t)}) {
        p = v + s * (r.center - v);
        if ((r.G * p - r.w).maxCoeff() <= 0) return true;
    }
    return false;
}

class Merger {
  public:
    Merger(const ParamBox& box, const MergeOptions& opt)
        : bounds_(poly::lp_bounds(box.lo, box.hi)), tol_(opt.tol), quick_refusal_(opt.quick_refusal) {}

    // Points of r near its vertices (0 columns where there are too many subsystems to
    // enumerate). A computed vertex meets r's rows within tol.vertex, which in a sliver (radius
    // 1e-12) can be 1e-4 away from r: each is pulled towards the centre until every row holds,
    // so that the quick refusal never refuses a pair the LPs would merge.
    Eigen::MatrixXd points_inside(const LawRegion& r) const {
        Eigen::MatrixXd V;
        if (!poly::vertices(r.G, r.w, tol_.vertex, tol_.max_vertex_subsets, V)) V.resize(r.G.cols(), 0);
        const Eigen::VectorXd at_centre = r.G * r.center - r.w;
        Eigen::Index kept = 0;
        Eigen::VectorXd p;
        for (Eigen::Index c = 0; c < V.cols(); ++c)
            if (pull_inside(r, at_centre, V.col(c), p)) V.col(kept++) = p;
        V.conservativeResize(Eigen::NoChange, kept);
        return V;
    }

    // env(P, Q) if it equals P u Q (then true and E is it, facets only). VP, VQ: points_inside.
    bool convex_union(const LawRegion& P, const Eigen::MatrixXd& VP, const LawRegion& Q, const Eigen::MatrixXd& VQ,
                      LawRegion& E) const {
        if (quick_refusal_ && clearly_not_convex(P, VP, Q, VQ)) return false;
        Eigen::MatrixXd G(P.G.rows() + Q.G.rows(), P.G.cols());
        Eigen::VectorXd w(G.rows());
        Eigen::Index n = 0;
        std::vector<int> P_out, Q_out;
        envelope_rows(P, Q, G, w, n, P_out);
        envelope_rows(Q, P, G, w, n, Q_out);
        G.conservativeResize(n, Eigen::NoChange);
        w.conservativeResize(n);
        if (!rest_in(G, w, P, P_out, Q)) return false;
        E.law = P.law;
        return set_polytope(G, w, bounds_, tol_.min_radius, E);  // P u Q holds both balls: thick enough
    }

  private:
    // The rows of A valid over B appended to (G, w) at n; the others' indices in out.
    void envelope_rows(const LawRegion& A, const LawRegion& B, Eigen::MatrixXd& G, Eigen::VectorXd& w, Eigen::Index& n,
                       std::vector<int>& out) const {
        for (Eigen::Index i = 0; i < A.G.rows(); ++i)
            if (holds_over(B.G, B.w, A.G.row(i), A.w(i))) {
                G.row(n) = A.G.row(i);
                w(n++) = A.w(i);
            } else {
                out.push_back(static_cast<int>(i));
            }
    }

    // env \ P is covered by the pieces env n {a x >= b} for the rows P_out of P that env
    // (G, w) lacks: true if each lies in Q.
    bool rest_in(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const LawRegion& P, const std::vector<int>& P_out,
                 const LawRegion& Q) const {
        const Eigen::Index n = G.rows();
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
        return true;
    }

    // A midpoint of a point of P and a point of Q (near vertices; or a centre and such a
    // point, where there are many) outside both by tol.merge_refusal (far above the LPs'
    // tol.merge): P u Q is not convex. Most neighbour pairs fail this way; deciding them
    // without the envelope's LPs (one per row of P and Q) is what makes merging fast. Only
    // refuses: a merge is still decided by the LPs.
    bool clearly_not_convex(const LawRegion& P, const Eigen::MatrixXd& VP, const LawRegion& Q,
                            const Eigen::MatrixXd& VQ) const {
        const double margin = tol_.merge_refusal;
        const auto outside_both = [&](const Eigen::VectorXd& x) {
            return (P.G * x - P.w).maxCoeff() > margin && (Q.G * x - Q.w).maxCoeff() > margin;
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

    // g x <= h + tol.merge on all of {G x <= w} (also when that set is empty).
    bool holds_over(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const Eigen::RowVectorXd& g, double h) const {
        const lp::Result r =
            lp::maximize_near(G, w, poly::all_rows(G.rows()), g.transpose(), bounds_, h + tol_.merge, poly::close_call);
        if (r.status == lp::Status::Infeasible) return true;
        return r.status == lp::Status::Optimal && r.value <= h + tol_.merge;
    }

    lp::Bounds bounds_;
    Tolerances tol_;
    bool quick_refusal_;
};

struct GroupResult {
    std::vector<LawRegion> regions;
    std::size_t pairs = 0, merges = 0;
};

// The regions of one law while they merge: a region absorbs neighbours one at a time.
class GroupMerge {
  public:
    GroupMerge(const Merger& merger, const std::vector<const LawRegion*>& group, const Tolerances& tol)
        : merger_(merger),
          adj_(neighbours(group, tol)),
          V_(group.size()),
          have_V_(group.size(), 0),
          alive_(group.size(), 1) {
        for (const LawRegion* r : group) cur_.push_back(*r);
    }

    // Every region in index order absorbs neighbours until none merges.
    GroupResult run() {
        for (std::size_t i = 0; i < cur_.size(); ++i)
            if (alive_[i])
                while (absorb_a_neighbour(i)) {
                }
        for (std::size_t i = 0; i < cur_.size(); ++i)
            if (alive_[i]) res_.regions.push_back(std::move(cur_[i]));
        return std::move(res_);
    }

  private:
    // Region i absorbs its first live neighbour (by index) whose union with it is convex;
    // false if there is none.
    bool absorb_a_neighbour(std::size_t i) {
        for (int j : adj_[i]) {
            const std::size_t uj = static_cast<std::size_t>(j);
            if (!alive_[uj]) continue;
            ++res_.pairs;
            LawRegion E;
            if (!merger_.convex_union(cur_[i], points_of(i), cur_[uj], points_of(uj), E)) continue;
            ++res_.merges;
            cur_[i] = std::move(E);
            have_V_[i] = 0;
            alive_[uj] = 0;
            take_neighbours(i, j);
            return true;
        }
        return false;
    }

    // j's neighbours become i's (j merged into i).
    void take_neighbours(std::size_t i, int j) {
        std::set<int> moved = std::move(adj_[static_cast<std::size_t>(j)]);
        for (int k : moved) {
            adj_[static_cast<std::size_t>(k)].erase(j);
            if (k != static_cast<int>(i)) {
                adj_[static_cast<std::size_t>(k)].insert(static_cast<int>(i));
                adj_[i].insert(k);
            }
        }
        adj_[i].erase(j);
    }

    // Merger::points_inside of region i, computed when first needed.
    const Eigen::MatrixXd& points_of(std::size_t i) {
        if (!have_V_[i]) V_[i] = merger_.points_inside(cur_[i]);
        have_V_[i] = 1;
        return V_[i];
    }

    const Merger& merger_;
    std::vector<LawRegion> cur_;
    std::vector<std::set<int>> adj_;
    std::vector<Eigen::MatrixXd> V_;
    std::vector<char> have_V_, alive_;
    GroupResult res_;
};

// The regions by law (the pieces without a law last), and the order to merge them in:
// largest groups first, so that the threads finish together.
std::vector<std::vector<const LawRegion*>> law_groups(const FirstMovePartition& in, std::vector<std::size_t>& order) {
    std::vector<std::vector<const LawRegion*>> groups(in.laws.size() + 1);
    for (const LawRegion& r : in.regions) groups[static_cast<std::size_t>(r.law)].push_back(&r);
    order.resize(groups.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return groups[a].size() > groups[b].size(); });
    return groups;
}

}  // namespace

FirstMovePartition merge_regions(const FirstMovePartition& in, const MergeOptions& opt, MergeStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::size_t> order;
    const std::vector<std::vector<const LawRegion*>> groups = law_groups(in, order);
    const Merger merger(in.box, opt);
    std::vector<GroupResult> results(groups.size());
    parallel(opt.threads, order.size(),
             [&](std::size_t i) { results[order[i]] = GroupMerge(merger, groups[order[i]], opt.tol).run(); });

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
