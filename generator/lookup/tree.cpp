#include "lookup/tree.hpp"

#include "core/error.hpp"
#include "numerics/lp.hpp"
#include "core/parallel.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <random>
#include <unordered_map>

namespace empcc {

int PointLocationTree::locate(const Eigen::VectorXd& theta, int* tests) const {
    int code = root, n = 0;
    while (code >= 0) {
        const TreeNode& node = nodes[static_cast<std::size_t>(code)];
        const Hyperplane& h = planes[static_cast<std::size_t>(node.plane)];
        code = node.child[h.a.dot(theta) <= h.b ? 0 : 1];
        ++n;
    }
    if (tests) *tests = n;
    const int leaf = leaf_of(code);
    return leaf == laws ? -1 : leaf;
}

namespace {

constexpr double side_tol = 1e-9;       // a bounding box within this of a plane is on one side
constexpr double plane_quantum = 1e-10; // planes closer than this are shared
constexpr double plane_key_quantum = 1e-7;  // neighbours' shared facets agree to ~1e-10
constexpr double vertex_tol = 1e-9;     // a vertex satisfies every row within this
constexpr std::size_t max_vertex_subsets = 50'000;
constexpr double cap_min_radius = 1e-7;  // see Builder::cap_ball
constexpr double radius_accuracy = 1e-9;  // of the validated Chebyshev LPs (poly::chebyshev)
constexpr std::size_t agree_max_members = 32;  // see Builder::agreeing_law
// Cells at this depth are built as independent subtrees, in parallel (see Builder::run): 2^6
// of them at most, enough to keep a few threads busy, fixed so the tree does not depend on
// the number of threads.
constexpr std::size_t parallel_depth = 6;

class Builder {
public:
    Builder(const FirstMovePartition& p, const TreeOptions& opt)
        : p_(p), opt_(opt), bounds_{p.box.lo, p.box.hi}, hulls_(p.regions.size()) {
        parallel(opt.threads, p.regions.size(), [&](std::size_t i) { hulls_[i] = hull_points(p.regions[i]); });
        laws_ = static_cast<int>(p.laws.size());
        zero_ = Eigen::VectorXd::Zero(p.box.lo.size());
        mark_law_boundaries();
    }

    // The cells at parallel_depth are left pending by the first pass, built as subtrees of
    // their own on TreeOptions::threads threads, then everything is numbered in pre-order (nodes and
    // planes in order of first use): the tree a single depth-first pass would build.
    PointLocationTree run() {
        Members all;
        for (std::size_t i = 0; i < p_.regions.size(); ++i)
            if (hulls_[i].cols() > 0) all.push_back({static_cast<int>(i), p_.regions[i].center, p_.regions[i].radius});
        Fragment top;
        std::vector<Hyperplane> path;
        top.root = build(top, path, all, {}, true);
        std::vector<Fragment> sub(top.pending.size());
        parallel(opt_.threads, sub.size(), [&](std::size_t i) {
            Cell& cell = top.pending[i];
            sub[i].root = build(sub[i], cell.path, cell.members, cell.thin, false);
            cell = Cell();  // its members are no longer needed
        });
        PointLocationTree tree;
        tree.laws = laws_;
        std::map<std::vector<long long>, int> plane_ids;
        tree.root = renumber(top, sub, top, top.root, tree, plane_ids);
        const auto count = [&](const Fragment& f) {
            tree.depth = std::max(tree.depth, f.depth);
            tree.forced_leaves += f.forced_leaves;
            tree.agreed_leaves += f.agreed_leaves;
            tree.agree_gap = std::max(tree.agree_gap, f.agree_gap);
            tree.thin_splits += f.thin_splits;
        };
        count(top);
        for (const Fragment& f : sub) count(f);
        return tree;
    }

private:
    // A region meeting the current cell, with a ball inside its part there.
    struct Member {
        int region;
        Eigen::VectorXd inside;  // centre
        double radius = 0;
        bool thin = false;  // a part thinner than keep_radius, split out (see unserved)
    };
    using Members = std::vector<Member>;
    // Regions whose part in the cell is thinner than keep_radius (no ball: their parts only
    // matter where the law serving a leaf is not theirs, see unserved). Sorted.
    using Thin = std::vector<int>;

    struct Cell {
        std::vector<Hyperplane> path;
        Members members;
        Thin thin;
    };

    // A subtree under construction, numbered on its own: nodes (child codes >= 0 are its
    // nodes, < 0 leaf codes, <= pending_code(0) its pending cells) and its planes.
    struct Fragment {
        int root = 0;
        std::vector<TreeNode> nodes;
        std::vector<Hyperplane> planes;
        std::map<std::vector<long long>, int> plane_ids;
        std::vector<Cell> pending;
        int depth = 0;
        std::size_t forced_leaves = 0, agreed_leaves = 0, thin_splits = 0;
        double agree_gap = 0;
    };
    int pending_code(std::size_t i) const { return PointLocationTree::leaf_code(laws_ + 1) - static_cast<int>(i); }

    struct Split {
        Hyperplane h;
        std::size_t worst = 0, straddling = 0;
        Members left, right, both;  // by hull points
        Thin thin_left, thin_right;  // straddlers' parts thinner than keep_radius (see assign)
    };

    // Points whose convex hull contains the region: its vertices, or where there are too many
    // subsystems to enumerate them, the corners of its bounding box in the parameter box; none
    // if no part of it lies in the box.
    Eigen::MatrixXd hull_points(const LawRegion& r) const {
        Eigen::MatrixXd V;
        if (poly::vertices(r.G, r.w, vertex_tol, max_vertex_subsets, V) && V.cols() > 0) {
            const bool inside = (V.rowwise().minCoeff() - p_.box.lo).minCoeff() >= 0 &&
                                (p_.box.hi - V.rowwise().maxCoeff()).minCoeff() >= 0;
            Eigen::VectorXd centre;
            if (!inside && poly::chebyshev(r.G, r.w, bounds_, centre) < 0) V.resize(r.G.cols(), 0);
            return V;
        }
        const poly::BoundingBox box = poly::bounding_box(r.G, r.w, bounds_);
        if (!box.valid) {
            Eigen::VectorXd centre;
            if (poly::chebyshev(r.G, r.w, bounds_, centre) < 0) return V;  // none of it in the box
            throw NumericalError("tree: no bounding box for a region (LP failed)");
        }
        const Eigen::Index d = r.G.cols();
        V.resize(d, Eigen::Index(1) << d);
        for (Eigen::Index c = 0; c < V.cols(); ++c)
            for (Eigen::Index i = 0; i < d; ++i) V(i, c) = (c >> i) & 1 ? box.hi(i) : box.lo(i);
        return V;
    }

    // A facet whose regions across all have the region's own law separates nothing the tree
    // must tell apart: as a split plane it would only cut through same-law (mostly
    // saturated) areas. Such facets are tried only when nothing else splits a cell.
    void mark_law_boundaries() {
        std::unordered_map<std::uint64_t, std::vector<std::pair<int, int>>> by_plane;  // key -> (region, side)
        std::vector<std::vector<std::uint64_t>> keys(p_.regions.size());
        std::vector<std::vector<int>> sides(p_.regions.size());
        for (std::size_t r = 0; r < p_.regions.size(); ++r)
            for (Eigen::Index i = 0; i < p_.regions[r].G.rows(); ++i) {
                int side = 0;
                keys[r].push_back(poly::hyperplane_key(p_.regions[r].G.row(i), p_.regions[r].w(i), plane_key_quantum, side));
                sides[r].push_back(side);
                by_plane[keys[r].back()].emplace_back(static_cast<int>(r), side);
            }
        law_boundary_.resize(p_.regions.size());
        for (std::size_t r = 0; r < p_.regions.size(); ++r)
            for (std::size_t i = 0; i < keys[r].size(); ++i) {
                bool across = false, other_law = false;
                for (const auto& [q, side] : by_plane[keys[r][i]])
                    if (side != sides[r][i]) {
                        across = true;
                        other_law |= p_.regions[static_cast<std::size_t>(q)].law != p_.regions[r].law;
                    }
                law_boundary_[r].push_back(!across || other_law);
            }
    }

    int law_of(const Member& m) const { return p_.regions[static_cast<std::size_t>(m.region)].law; }

    enum class Leaf { one_law, clipped, agreeing };

    // The law a leaf would serve the cell with (-1: the cell must be split), and why (for
    // agreeing laws, gap: their largest difference).
    int leaf_law(const std::vector<Hyperplane>& path, const Members& R, Leaf& kind, double& gap) const {
        kind = Leaf::one_law;
        if (R.empty()) return laws_;
        const int law = law_of(R[0]);
        if (std::all_of(R.begin(), R.end(), [&](const Member& m) { return law_of(m) == law; })) return law;
        kind = Leaf::clipped;
        if (const int clipped = clipped_law(path, R); clipped >= 0) return clipped;
        kind = Leaf::agreeing;
        return agreeing_law(path, R, gap);
    }

    // The child code of the cell {path} n box holding the regions R and the thin parts T,
    // built into f (or left pending in f at parallel_depth if defer).
    int build(Fragment& f, std::vector<Hyperplane>& path, Members R, Thin T, bool defer) {
        f.depth = std::max(f.depth, static_cast<int>(path.size()));
        Leaf kind = Leaf::one_law;
        double gap = 0;
        if (const int law = leaf_law(path, R, kind, gap); law >= 0) {
            Members promoted = unserved(law, path, T);
            if (promoted.empty()) {
                if (kind == Leaf::agreeing) {
                    ++f.agreed_leaves;
                    f.agree_gap = std::max(f.agree_gap, gap);
                }
                return PointLocationTree::leaf_code(law);
            }
            // The thin parts the law does not serve become members: the cell is split until a
            // law that serves them does (T shrinks, so this ends).
            f.thin_splits += promoted.size();
            R.insert(R.end(), promoted.begin(), promoted.end());
            std::sort(R.begin(), R.end(), [](const Member& a, const Member& b) { return a.region < b.region; });
            return build(f, path, std::move(R), std::move(T), defer);
        }
        if (defer && path.size() == parallel_depth) {
            f.pending.push_back({path, std::move(R), std::move(T)});
            return pending_code(f.pending.size() - 1);
        }
        Split s;
        if (!choose(path, R, s)) {
            ++f.forced_leaves;
            return forced_leaf(path, R);
        }
        split_thin(T, s);
        const int node = static_cast<int>(f.nodes.size());
        f.nodes.emplace_back();
        f.nodes[static_cast<std::size_t>(node)].plane = plane_index(f.planes, f.plane_ids, s.h);
        path.push_back(s.h);
        const int left = build(f, path, std::move(s.left), std::move(s.thin_left), defer);
        path.back() = {-s.h.a, -s.h.b};
        const int right = build(f, path, std::move(s.right), std::move(s.thin_right), defer);
        path.pop_back();
        f.nodes[static_cast<std::size_t>(node)].child[0] = left;
        f.nodes[static_cast<std::size_t>(node)].child[1] = right;
        return node;
    }

    // The thin parts of the cell on each side of s's plane, by hull points (a region across
    // the plane goes to both sides: its part there is no thicker), with the straddlers' new
    // thin parts (already in s).
    void split_thin(const Thin& T, Split& s) const {
        for (const int t : T) {
            const Eigen::RowVectorXd v = s.h.a * hulls_[static_cast<std::size_t>(t)];
            if (v.minCoeff() < s.h.b + side_tol) s.thin_left.push_back(t);
            if (v.maxCoeff() > s.h.b - side_tol) s.thin_right.push_back(t);
        }
        std::sort(s.thin_left.begin(), s.thin_left.end());
        std::sort(s.thin_right.begin(), s.thin_right.end());
    }

    // The thin parts of T (other laws than l) that law l, clamped, does not serve within
    // thin_tol, as members (their ball in the cell); those thinner than the radii's accuracy
    // are left out (nothing finer can be split), and removed from T with the returned ones.
    // Nothing with thin_tol = 0.
    Members unserved(int l, const std::vector<Hyperplane>& path, Thin& T) const {
        Members out;
        if (opt_.thin_tol <= 0) return out;
        Thin keep;
        for (const int t : T) {
            if (p_.regions[static_cast<std::size_t>(t)].law == l || serves_part(l, t, path)) {
                keep.push_back(t);
                continue;
            }
            Member m{t, Eigen::VectorXd(), 0, true};
            m.radius = thickness(p_.regions[static_cast<std::size_t>(t)], path, std::nullopt, m.inside);
            if (m.radius > radius_accuracy) out.push_back(std::move(m));
        }
        T = std::move(keep);
        return out;
    }

    // |clamp(law l) - clamp(law of region t)| <= thin_tol over t's part in the cell (one law
    // of infeasibility, l = laws_, serves no part): by t's hull points first (sufficient for
    // the affine difference, and for both laws beyond one bound), then by LP.
    bool serves_part(int l, int t, const std::vector<Hyperplane>& path) const {
        if (l == laws_) return false;
        const FirstMoveLaw& A = p_.laws[static_cast<std::size_t>(l)];
        const FirstMoveLaw& B = p_.laws[static_cast<std::size_t>(p_.regions[static_cast<std::size_t>(t)].law)];
        const FirstMoveLaw d = difference(A, t);
        if (((d.K0 * hulls_[static_cast<std::size_t>(t)]).array() + d.k0).abs().maxCoeff() <= opt_.thin_tol) return true;
        for (const int sat : {1, -1})
            if (std::isfinite(bound_of(sat)) && beyond_at_hull(A, t, sat) && beyond_at_hull(B, t, sat)) return true;
        // In y = theta - (t's centre), as in serves_all. Thin parts are often gone from the
        // cell (split_thin keeps them on both sides of planes across their regions): GLPK's
        // word for that is enough, a part it cannot find is at most 1e-10 thick.
        const Eigen::VectorXd& c = p_.regions[static_cast<std::size_t>(t)].center;
        const lp::Result hi = maximize_in_cell(t, path, d.K0.transpose(), c, true);
        if (hi.status == lp::Status::Infeasible) return true;  // no part here
        const lp::Result lo = maximize_in_cell(t, path, -d.K0.transpose(), c);
        if (hi.status != lp::Status::Optimal || lo.status != lp::Status::Optimal) return false;
        if (std::max(std::abs(d.at(c) + hi.value), std::abs(d.at(c) - lo.value)) <= opt_.thin_tol) return true;
        // Both laws beyond one bound over the part: min sat (L - bound) >= 0 for each.
        const auto beyond = [&](const FirstMoveLaw& L, int sat) {
            const lp::Result r = maximize_in_cell(t, path, -sat * L.K0.transpose(), c);
            return r.status == lp::Status::Optimal && -r.value + sat * (L.at(c) - bound_of(sat)) >= -p_.law_tol;
        };
        for (const int sat : {1, -1})
            if (std::isfinite(bound_of(sat)) && beyond(A, sat) && beyond(B, sat)) return true;
        return false;
    }

    // The code `code` of fragment f (top: the first pass, sub: its pending cells' subtrees)
    // copied into tree in pre-order.
    int renumber(const Fragment& top, const std::vector<Fragment>& sub, const Fragment& f, int code,
                 PointLocationTree& tree, std::map<std::vector<long long>, int>& plane_ids) const {
        if (&f == &top && code <= pending_code(0)) {
            const Fragment& s = sub[static_cast<std::size_t>(pending_code(0) - code)];
            return renumber(top, sub, s, s.root, tree, plane_ids);
        }
        if (code < 0) return code;
        const TreeNode& n = f.nodes[static_cast<std::size_t>(code)];
        const int node = static_cast<int>(tree.nodes.size());
        tree.nodes.emplace_back();
        tree.nodes[static_cast<std::size_t>(node)].plane =
            plane_index(tree.planes, plane_ids, f.planes[static_cast<std::size_t>(n.plane)]);
        for (int c = 0; c < 2; ++c) {
            const int child = renumber(top, sub, f, n.child[c], tree, plane_ids);
            tree.nodes[static_cast<std::size_t>(node)].child[c] = child;
        }
        return node;
    }

    double bound_of(int sat) const { return sat > 0 ? opt_.u_max : opt_.u_min; }

    // sat (L - bound_of(sat)) >= 0 on the points whose hull holds region r (L is affine: then
    // on its part in any cell too), within the law tolerance; no LP.
    bool beyond_at_hull(const FirstMoveLaw& L, int r, int sat) const {
        const Eigen::RowVectorXd at_hull = (L.K0 * hulls_[static_cast<std::size_t>(r)]).array() + (L.k0 - bound_of(sat));
        return (sat * at_hull.array()).minCoeff() >= -p_.law_tol;
    }

    // +1 / -1 if law l is u0 = u_max / u_min (K0 = 0), else 0.
    int saturation(int l) const {
        const FirstMoveLaw& law = p_.laws[static_cast<std::size_t>(l)];
        if (law.K0.cwiseAbs().maxCoeff() > p_.law_tol) return 0;
        if (std::abs(law.k0 - opt_.u_max) <= p_.law_tol) return 1;
        if (std::abs(law.k0 - opt_.u_min) <= p_.law_tol) return -1;
        return 0;
    }

    // The runtime clamps u0 to [u_min, u_max], so one unsaturated law l serves a cell whose
    // other regions are saturated if l, clamped, gives their value on their part of the cell:
    // l >= u_max (or <= u_min) there, within the law tolerance (one LP per saturated region;
    // Kvasnica and Fikar's clipping). Returns l, or -1.
    int clipped_law(const std::vector<Hyperplane>& path, const Members& R) const {
        int free_law = -1;
        for (const Member& m : R) {
            const int l = law_of(m);
            if (l == laws_) return -1;  // no law serves where the QP is infeasible
            if (saturation(l) != 0) continue;
            if (free_law >= 0 && l != free_law) return -1;
            free_law = l;
        }
        if (free_law < 0) return -1;
        const FirstMoveLaw& law = p_.laws[static_cast<std::size_t>(free_law)];
        for (const Member& m : R) {
            const int sat = saturation(law_of(m));
            if (sat == 0) continue;
            const double bound = bound_of(sat);
            if (beyond_at_hull(law, m.region, sat)) continue;
            // The worst of sat * (l - bound) over the region's part in the cell.
            const lp::Result res = maximize_in_cell(m.region, path, -sat * law.K0.transpose(), zero_);
            if (res.status == lp::Status::Infeasible) continue;
            if (res.status != lp::Status::Optimal || -res.value + sat * (law.k0 - bound) < -p_.law_tol) return -1;
        }
        return free_law;
    }

    // Degenerate partitions describe one optimiser by several overlapping regions (bases of
    // one degenerate active set: the certificate's same-optimiser overlaps) whose first-move
    // laws differ in their coefficients by more than law_tol yet agree in value where they
    // overlap; no plane tells them apart (a forced leaf otherwise; c = 5: 6 such cells, the
    // forced leaves of c = 50 in 5 blocks are not these). A cell is a leaf of law l when every
    // other law in it is within agree_tol of l over its region's part in the cell: at the
    // ball centres first (a necessary condition, no LP), then over the hull points
    // (sufficient), else two LPs. The laws of the two thickest members are tried. Returns l,
    // or -1.
    int agreeing_law(const std::vector<Hyperplane>& path, const Members& R, double& gap) const {
        if (opt_.agree_tol <= 0 || R.size() > agree_max_members) return -1;
        std::vector<std::pair<double, int>> thickest;  // (radius, law), one per law
        for (const Member& m : R) {
            if (law_of(m) == laws_) return -1;
            auto it = std::find_if(thickest.begin(), thickest.end(), [&](const auto& t) { return t.second == law_of(m); });
            if (it == thickest.end()) thickest.emplace_back(m.radius, law_of(m));
            else it->first = std::max(it->first, m.radius);
        }
        std::stable_sort(thickest.begin(), thickest.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
        for (std::size_t c = 0; c < std::min<std::size_t>(2, thickest.size()); ++c) {
            gap = 0;
            if (serves_all(thickest[c].second, path, R, gap)) return thickest[c].second;
        }
        return -1;
    }

    // |law l - law of m| <= agree_tol over m's part in the cell for every m of R; the largest
    // difference certified in *gap (by hull points or LP; 0 for members of law l).
    bool serves_all(int l, const std::vector<Hyperplane>& path, const Members& R, double& gap) const {
        const FirstMoveLaw& L = p_.laws[static_cast<std::size_t>(l)];
        for (const Member& m : R)
            if (law_of(m) != l && std::abs(difference(L, m.region).at(m.inside)) > opt_.agree_tol) return false;
        for (const Member& m : R) {
            if (law_of(m) == l) continue;
            const FirstMoveLaw d = difference(L, m.region);
            const Eigen::RowVectorXd at_hull = (d.K0 * hulls_[static_cast<std::size_t>(m.region)]).array() + d.k0;
            double worst = at_hull.cwiseAbs().maxCoeff();
            if (worst > opt_.agree_tol) {
                // In y = theta - m.inside the LPs' values are d's variation over the part, small
                // where the laws agree: their accuracy (relative to the value) is then absolute,
                // where K0 theta itself may be ~1e5 in slivers.
                const lp::Result hi = maximize_in_cell(m.region, path, d.K0.transpose(), m.inside);
                const lp::Result lo = maximize_in_cell(m.region, path, -d.K0.transpose(), m.inside);
                if (hi.status == lp::Status::Infeasible || lo.status == lp::Status::Infeasible) continue;
                if (hi.status != lp::Status::Optimal || lo.status != lp::Status::Optimal) return false;
                const double at = d.at(m.inside);
                worst = std::max(std::abs(at + hi.value), std::abs(at - lo.value));
                if (worst > opt_.agree_tol) return false;
            }
            gap = std::max(gap, worst);
        }
        return true;
    }

    // law l minus the law of m, as an affine function.
    FirstMoveLaw difference(const FirstMoveLaw& l, int r) const {
        const FirstMoveLaw& o = p_.laws[static_cast<std::size_t>(p_.regions[static_cast<std::size_t>(r)].law)];
        return {l.K0 - o.K0, l.k0 - o.k0, Eigen::VectorXd()};
    }

    // max c (theta - origin) over region r n {path} (GLPK's "empty" trusted if trust_empty).
    lp::Result maximize_in_cell(int r, const std::vector<Hyperplane>& path, const Eigen::VectorXd& c,
                                const Eigen::VectorXd& origin, bool trust_empty = false) const {
        Eigen::MatrixXd G;
        Eigen::VectorXd w;
        in_cell(p_.regions[static_cast<std::size_t>(r)], path, std::nullopt, G, w);
        w -= G * origin;
        const lp::Bounds b{bounds_.lo - origin, bounds_.hi - origin};
        return trust_empty ? lp::maximize_or_empty(G, w, poly::all_rows(G.rows()), c, b)
                           : lp::maximize(G, w, poly::all_rows(G.rows()), c, b);
    }

    // G theta <= w: r's rows, the path's, then h's if given (r n {path} n {h}).
    static void in_cell(const LawRegion& r, const std::vector<Hyperplane>& path, const std::optional<Hyperplane>& h,
                        Eigen::MatrixXd& G, Eigen::VectorXd& w) {
        const Eigen::Index m = r.G.rows(), k = static_cast<Eigen::Index>(path.size()), e = h ? 1 : 0;
        G.resize(m + k + e, r.G.cols());
        w.resize(G.rows());
        G.topRows(m) = r.G;
        w.head(m) = r.w;
        for (Eigen::Index i = 0; i < k; ++i) {
            G.row(m + i) = path[static_cast<std::size_t>(i)].a;
            w(m + i) = path[static_cast<std::size_t>(i)].b;
        }
        if (h) {
            G.row(m + k) = h->a;
            w(m + k) = h->b;
        }
    }

    // No plane leaves regions on both sides: the regions' parts outside each other are
    // thinner than keep_radius here (overlaps at the rounding scale of shared facets). The law
    // of the region with the thickest part in the cell serves it; counted in the stats.
    int forced_leaf(const std::vector<Hyperplane>& path, const Members& R) const {
        int best = law_of(R[0]);
        double radius = -1;
        for (const Member& m : R) {
            Eigen::VectorXd c;
            const double r = thickness(p_.regions[static_cast<std::size_t>(m.region)], path, std::nullopt, c);
            if (r > radius) {
                radius = r;
                best = law_of(m);
            }
        }
        return PointLocationTree::leaf_code(best);
    }

    // The plane with the smallest larger child (hull-point counts) that, with straddlers
    // assigned by LP, leaves regions on both sides and fewer than all on at least one: facets
    // of a sample of R first, then of all of R (one of them always separates two laws: a
    // point of one region outside another violates one of the other's facets). Only planes
    // with the inside points of R on both sides are tried: they surely cut the cell.
    bool choose(const std::vector<Hyperplane>& path, const Members& R, Split& best) {
        const std::size_t sample = static_cast<std::size_t>(opt_.candidate_regions);
        for (const bool everything : {false, true}) {
            if (everything && R.size() <= sample) break;
            std::vector<Split> cands = candidates(path, R, everything ? R.size() : sample, !everything);
            std::stable_sort(cands.begin(), cands.end(), [](const Split& a, const Split& b) {
                return a.worst != b.worst ? a.worst < b.worst : a.straddling < b.straddling;
            });
            // The first exact_candidates planes that split (in estimated order) are scored again
            // after the LP assignment; the best of them is taken.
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
            if (assigned > 0) return true;
        }
        return false;
    }

    std::vector<Split> candidates(const std::vector<Hyperplane>& path, const Members& R, std::size_t count,
                                  bool law_boundaries_only) const {
        std::map<std::vector<long long>, bool> seen;
        for (const Hyperplane& h : path) seen[key(h)] = true;
        std::vector<Split> out;
        const std::size_t n = std::min(count, R.size());
        for (std::size_t k = 0; k < n; ++k) {
            const LawRegion& r = p_.regions[static_cast<std::size_t>(R[k * R.size() / n].region)];
            const std::vector<char>& boundary = law_boundary_[static_cast<std::size_t>(R[k * R.size() / n].region)];
            for (Eigen::Index i = 0; i < r.G.rows(); ++i) {
                if (law_boundaries_only && !boundary[static_cast<std::size_t>(i)]) continue;
                Split s;
                s.h = {r.G.row(i), r.w(i)};
                if (!seen.emplace(key(s.h), true).second || !seen.emplace(key({-s.h.a, -s.h.b}), true).second) continue;
                bool below = false, above = false;
                for (const Member& m : R) {
                    const double v = s.h.a.dot(m.inside) - s.h.b, margin = keep_above(m);
                    below |= v < -margin;
                    above |= v > margin;
                }
                if (!below || !above) continue;
                classify(R, s);
                out.push_back(std::move(s));
            }
        }
        return out;
    }

    void classify(const Members& R, Split& s) const {
        for (const Member& m : R) {
            const Eigen::RowVectorXd v = s.h.a * hulls_[static_cast<std::size_t>(m.region)];
            if (v.maxCoeff() <= s.h.b + side_tol) s.left.push_back(m);
            else if (v.minCoeff() >= s.h.b - side_tol) s.right.push_back(m);
            else s.both.push_back(m);
        }
        // The tree has to tell laws apart, not regions: count distinct laws on each side.
        s.worst = score(distinct_laws(s.left, &s.both), distinct_laws(s.right, &s.both));
        s.straddling = s.both.size();
    }

    // Distinct laws left and right: the larger (worst-case depth), plus the total weighted by
    // split_weight (laws on both sides are duplicated further down).
    std::size_t score(std::size_t left, std::size_t right) const {
        return std::max(left, right) + static_cast<std::size_t>(opt_.split_weight * static_cast<double>(left + right));
    }

    std::size_t distinct_laws(const Members& side, const Members* more = nullptr) const {
        std::vector<int> l;
        for (const Member& m : side) l.push_back(law_of(m));
        if (more)
            for (const Member& m : *more) l.push_back(law_of(m));
        std::sort(l.begin(), l.end());
        return static_cast<std::size_t>(std::unique(l.begin(), l.end()) - l.begin());
    }

    // A member's part in a child cell is kept when thicker than this: keep_radius, or for a
    // thin part split out (see unserved) half its thickness in the cell, at least the radii's
    // accuracy.
    double keep_above(const Member& m) const {
        return m.thin ? std::max(radius_accuracy, std::min(opt_.keep_radius, m.radius / 2)) : opt_.keep_radius;
    }

    // Straddlers go to each side where their part in the child cell is thicker than
    // keep_above; false if a side ends up empty or both keep every region.
    bool assign(const std::vector<Hyperplane>& path, const Members& R, Split& s) const {
        Members left = s.left, right = s.right;
        const Hyperplane flipped{-s.h.a, -s.h.b};
        for (const Member& m : s.both) {
            const Hyperplane* const sides[] = {&s.h, &flipped};
            for (const Hyperplane* h : sides) {
                Member part{m.region, Eigen::VectorXd(), 0, m.thin};
                if (!cap_ball(m, *h, part))  // the member's ball says too little: one LP
                    part.radius = thickness(p_.regions[static_cast<std::size_t>(m.region)], path, *h, part.inside);
                if (part.radius > keep_above(m)) (h == &s.h ? left : right).push_back(std::move(part));
                else if (part.radius > 0 && law_of(m) != laws_) (h == &s.h ? s.thin_left : s.thin_right).push_back(m.region);
            }
        }
        if (left.empty() || right.empty() || (left.size() == R.size() && right.size() == R.size())) {
            s.thin_left.clear();
            s.thin_right.clear();
            return false;
        }
        const auto by_region = [](const Member& a, const Member& b) { return a.region < b.region; };
        std::sort(left.begin(), left.end(), by_region);
        std::sort(right.begin(), right.end(), by_region);
        s.left = std::move(left);
        s.right = std::move(right);
        return true;
    }

    // The cap of m's ball on the side h.a x <= h.b, of depth t = radius - d (d: the centre's
    // signed distance to the plane), holds a ball of radius t / 2: where that is thicker than
    // cap_min_radius (10 keep_radius, well above the LP radii's 1e-9 accuracy) it serves as
    // the part's ball without an LP. Those LPs were 81% of the tree's time (c = 5 / velocity
    // on 10 steps: 478,400 of them, 41.6 of 51.2 s; with the caps the tree takes 13.3 s and
    // has the same 14,137 nodes).
    bool cap_ball(const Member& m, const Hyperplane& h, Member& part) const {
        const double norm = h.a.norm();
        const double depth = m.radius - (h.a.dot(m.inside) - h.b) / norm;
        if (depth / 2 <= cap_min_radius) return false;
        part.radius = std::min(depth, 2 * m.radius) / 2;
        part.inside = m.inside - h.a.transpose() * ((m.radius - part.radius) / norm);
        return true;
    }

    // Inradius of r n {path} (n {h} if given) and its centre; -1 if empty.
    double thickness(const LawRegion& r, const std::vector<Hyperplane>& path, const std::optional<Hyperplane>& h,
                     Eigen::VectorXd& centre) const {
        Eigen::MatrixXd G;
        Eigen::VectorXd w;
        in_cell(r, path, h, G, w);
        return poly::chebyshev(G, w, bounds_, centre, std::nullopt);  // validated: keep_radius is above its 1e-9
    }

    static std::vector<long long> key(const Hyperplane& h) {
        std::vector<long long> k;
        for (Eigen::Index i = 0; i < h.a.size(); ++i) k.push_back(std::llround(h.a(i) / plane_quantum));
        k.push_back(std::llround(h.b / plane_quantum));
        return k;
    }

    static int plane_index(std::vector<Hyperplane>& planes, std::map<std::vector<long long>, int>& ids,
                           const Hyperplane& h) {
        const auto [it, fresh] = ids.emplace(key(h), static_cast<int>(planes.size()));
        if (fresh) planes.push_back(h);
        return it->second;
    }

    const FirstMovePartition& p_;
    const TreeOptions& opt_;
    lp::Bounds bounds_;  // the parameter box: the runtime clamps theta into it, so cells end there
    std::vector<Eigen::MatrixXd> hulls_;  // per region, see hull_points
    std::vector<std::vector<char>> law_boundary_;  // per region and facet, see mark_law_boundaries
    int laws_ = 0;
    Eigen::VectorXd zero_;  // the origin of theta
};

}  // namespace

PointLocationTree build_tree(const FirstMovePartition& partition, const TreeOptions& options, TreeStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    PointLocationTree tree = Builder(partition, options).run();
    if (stats) {
        TreeStats s;
        s.nodes = tree.nodes.size();
        s.planes = tree.planes.size();
        s.forced_leaves = tree.forced_leaves;
        s.agreed_leaves = tree.agreed_leaves;
        s.agree_gap = tree.agree_gap;
        s.thin_splits = tree.thin_splits;
        for (const TreeNode& n : tree.nodes)
            for (int c : n.child)
                if (c < 0) {
                    ++s.leaves;
                    if (PointLocationTree::leaf_of(c) == tree.laws) ++s.empty_leaves;
                }
        if (tree.root < 0) s.leaves = 1;
        s.depth = tree.depth;
        std::mt19937_64 rng(3);
        std::uniform_real_distribution<double> u(0, 1);
        const int samples = 20000;
        long total = 0;
        Eigen::VectorXd th(partition.box.lo.size());
        for (int k = 0; k < samples; ++k) {
            for (Eigen::Index i = 0; i < th.size(); ++i)
                th(i) = partition.box.lo(i) + u(rng) * (partition.box.hi(i) - partition.box.lo(i));
            int tests = 0;
            tree.locate(th, &tests);
            total += tests;
        }
        s.mean_depth = static_cast<double>(total) / samples;
        s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        *stats = s;
    }
    return tree;
}

}  // namespace empcc
