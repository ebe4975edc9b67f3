// Merging same-law regions, the half partition of an odd problem and the point-location tree,
// on hand-made partitions and on computed ones (double integrator; crane c = 5 with the
// velocity limit on 10 steps).
#include "core/error.hpp"
#include "lookup/merge.hpp"
#include "engine/mpqp.hpp"
#include "crane/qp.hpp"
#include "reference/reference_qp.hpp"
#include "lookup/tree.hpp"
#include "lookup/symmetry.hpp"
#include "numerics/polytope.hpp"
#include "support/problems.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

using namespace empcc;

namespace {

// The axis box [lo, hi] as a region of law `law`.
LawRegion box_region(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, int law) {
    LawRegion r;
    r.G.resize(4, 2);
    r.G << 1, 0, -1, 0, 0, 1, 0, -1;
    r.w.resize(4);
    r.w << hi(0), -lo(0), hi(1), -lo(1);
    r.center = (lo + hi) / 2;
    r.radius = (hi - lo).minCoeff() / 2;
    r.law = law;
    return r;
}

FirstMovePartition squares(const std::vector<std::pair<Eigen::Vector2d, int>>& corners_laws, int laws) {
    FirstMovePartition p;
    p.box.lo = Eigen::Vector2d(-2, -2);
    p.box.hi = Eigen::Vector2d(2, 2);
    p.law_tol = 1e-9;
    for (int l = 0; l < laws; ++l) p.laws.push_back({Eigen::RowVector2d(l, 0), 0, Eigen::Vector2d::Zero()});
    for (const auto& [lo, law] : corners_laws) p.regions.push_back(box_region(lo, lo + Eigen::Vector2d(1, 1), law));
    return p;
}

// A partition of [-1, 1]^2 with these laws, regions to be added.
FirstMovePartition unit_square(std::vector<FirstMoveLaw> laws) {
    FirstMovePartition p;
    p.box.lo = Eigen::Vector2d(-1, -1);
    p.box.hi = Eigen::Vector2d(1, 1);
    p.law_tol = 1e-12;
    p.laws = std::move(laws);
    return p;
}

// The region {a theta <= b for each row (a, b)} (rows scaled to unit normals) with a ball
// inside it (a lower bound of the radius does) and its law.
LawRegion polygon(const std::vector<std::pair<Eigen::Vector2d, double>>& rows, const Eigen::Vector2d& centre,
                  double radius, int law) {
    LawRegion r;
    r.G.resize(static_cast<Eigen::Index>(rows.size()), 2);
    r.w.resize(r.G.rows());
    for (Eigen::Index i = 0; i < r.G.rows(); ++i) {
        const auto& [a, b] = rows[static_cast<std::size_t>(i)];
        r.G.row(i) = a.transpose() / a.norm();
        r.w(i) = b / a.norm();
    }
    r.center = centre;
    r.radius = radius;
    r.law = law;
    return r;
}

double clamp(double u, const TreeOptions& o) { return std::min(o.u_max, std::max(o.u_min, u)); }

// Every feasible sample, and every region centre, gets the partition's (clamped) first move
// from the tree. Exact where the sample is more than keep_radius from a facet; random samples
// are (probability ~1e-7), and centres of regions thicker than 1e-7 are.
void check_tree(const MpQP& qp, const Partition& part, const FirstMovePartition& fm, const PointLocationTree& tree,
                const TreeOptions& opt, double tol) {
    const ParamBox& box = qp.theta_box;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Eigen::VectorXd> points;
    for (int s = 0; s < 20000; ++s) {
        Eigen::VectorXd th(box.lo.size());
        for (Eigen::Index i = 0; i < th.size(); ++i) th(i) = box.lo(i) + u(rng) * (box.hi(i) - box.lo(i));
        points.push_back(th);
    }
    for (const CriticalRegion& r : part.regions)
        if (r.radius > 1e-7) points.push_back(r.center);
    int located = 0;
    for (const Eigen::VectorXd& th : points) {
        const int i = locate(part, th, 1e-9);
        if (i < 0) {  // in no region: where the QP is infeasible the tree must say so too
            bool feasible = true;
            try {
                solve_reference_qp(qp, th);
            } catch (const NumericalError&) {
                feasible = false;
            }
            INFO("theta = " << th.transpose() << " in no region");
            if (!feasible) CHECK(tree.locate(th) == -1);
            continue;
        }
        ++located;
        const CriticalRegion& r = part.regions[static_cast<std::size_t>(i)];
        const int law = tree.locate(th);
        INFO("theta = " << th.transpose());
        REQUIRE(law >= 0);
        CHECK(std::abs(clamp(fm.laws[static_cast<std::size_t>(law)].at(th), opt) - clamp(r.K0.dot(th) + r.k0, opt)) <=
              tol);
    }
    CHECK(located > 10000);
}

}  // namespace

TEST_CASE("merge: four quadrants of one law become the square; an L of three squares stays two") {
    using V = Eigen::Vector2d;
    MergeStats st;
    const FirstMovePartition four =
        merge_regions(squares({{V(-1, -1), 0}, {V(0, -1), 0}, {V(-1, 0), 0}, {V(0, 0), 0}}, 1), {}, &st);
    REQUIRE(four.regions.size() == 1);
    CHECK(st.before == 4);
    CHECK(st.merges == 3);
    CHECK(four.regions[0].G.rows() == 4);  // the redundant inner rows are gone
    CHECK(four.regions[0].radius == Approx(1));

    const FirstMovePartition ell = merge_regions(squares({{V(0, 0), 0}, {V(1, 0), 0}, {V(0, 1), 0}}, 1));
    CHECK(ell.regions.size() == 2);

    // Two laws: the halves of each law merge, never across laws.
    const FirstMovePartition two =
        merge_regions(squares({{V(-1, -1), 0}, {V(0, -1), 1}, {V(-1, 0), 0}, {V(0, 0), 1}}, 2));
    REQUIRE(two.regions.size() == 2);
    CHECK(two.regions[0].law != two.regions[1].law);
    for (const LawRegion& r : two.regions) CHECK(r.radius == Approx(0.5));
}

TEST_CASE("tree: a leaf per law on hand-made squares, planes shared") {
    using V = Eigen::Vector2d;
    const FirstMovePartition p = squares({{V(-1, -1), 0}, {V(0, -1), 1}, {V(-1, 0), 0}, {V(0, 0), 1}}, 2);
    TreeStats st;
    const PointLocationTree t = build_tree(p, {}, &st);
    CHECK(t.nodes.size() == 1);  // x <= 0 tells the two laws apart
    CHECK(st.depth == 1);
    CHECK(t.locate(V(-0.5, 0.7)) == 0);
    CHECK(t.locate(V(0.5, -0.7)) == 1);
}

TEST_CASE("tree: overlapping regions whose laws agree there make one leaf; laws that differ stay forced") {
    // B = [0, 1] x [-1, 1] (u = 2 x + y) holds C = [0, 1] x [0, 1], whose law has another
    // coefficient (by delta) as a second basis of a degenerate active set would: no plane
    // separates C from B. A = [-1, 0] x [-1, 1] (u = x + y) needs a plane.
    using V = Eigen::Vector2d;
    for (const double delta : {1e-9, 1e-3}) {
        FirstMovePartition p;
        p.box.lo = V(-2, -2);
        p.box.hi = V(2, 2);
        p.law_tol = 1e-12;
        p.laws = {{Eigen::RowVector2d(1, 1), 0, V(-0.5, 0)},
                  {Eigen::RowVector2d(2, 1), 0, V(0.5, 0)},
                  {Eigen::RowVector2d(2 + delta, 1), 0, V(0.5, 0.5)}};
        p.regions = {box_region(V(-1, -1), V(0, 1), 0), box_region(V(0, -1), V(1, 1), 1),
                     box_region(V(0, 0), V(1, 1), 2)};
        TreeOptions opt;
        TreeStats off, on;
        build_tree(p, opt, &off);
        CHECK(off.forced_leaves >= 1);
        CHECK(off.agreed_leaves == 0);
        opt.agree_tol = 1e-8;
        const PointLocationTree t = build_tree(p, opt, &on);
        INFO("delta = " << delta);
        if (delta < opt.agree_tol) {
            CHECK(on.forced_leaves == 0);
            CHECK(on.agreed_leaves >= 1);
            CHECK(on.agree_gap == Approx(delta).epsilon(1e-3));  // the largest difference: at x = 1
            for (const V& th : {V(0.5, 0.5), V(0.99, 0.99), V(0.3, -0.5), V(-0.5, 0.2)}) {
                const int law = t.locate(th);
                REQUIRE(law >= 0);
                CHECK(std::abs(p.laws[static_cast<std::size_t>(law)].at(th) -
                               (th(0) < 0 ? th.sum() : 2 * th(0) + th(1))) <= 1e-8);
            }
        } else {
            CHECK(on.forced_leaves >= 1);
            CHECK(on.agreed_leaves == 0);
        }
    }
}

TEST_CASE(
    "tree: cells end at the box (the runtime clamps theta into it): regions meeting only outside are no members") {
    // A = {x <= 0} and B = {x >= 0} tell two laws apart with one plane inside [-1, 1]^2. C =
    // {y >= 1.5} (a third law) overlaps both, but only outside the box.
    using V = Eigen::Vector2d;
    FirstMovePartition p = unit_square({{Eigen::RowVector2d(0, 0), 0, V::Zero()},
                                        {Eigen::RowVector2d(1, 0), 0, V::Zero()},
                                        {Eigen::RowVector2d(2, 0), 0, V::Zero()}});
    p.regions = {polygon({{V(1, 0), 0}}, V(-0.5, 0), 0.5, 0), polygon({{V(-1, 0), 0}}, V(0.5, 0), 0.5, 1),
                 polygon({{V(0, -1), -1.5}}, V(0, 2), 0.5, 2)};
    TreeStats st;
    const PointLocationTree t = build_tree(p, {}, &st);
    CHECK(st.nodes == 1);
    CHECK(st.forced_leaves == 0);
    CHECK(t.locate(V(-0.5, 0.9)) == 0);
    CHECK(t.locate(V(0.5, -0.9)) == 1);
}

TEST_CASE("tree: a thin part of a region that no neighbour of its law serves is split out, not dropped") {
    // In [-1, 1]^2: the wedge S = {0 <= y <= 1e-3 x} (law +1) between B = {y <= 0} and
    // U = {y >= max(0, 1e-3 x)}, both cut at x = 1e-5 into a left half (law -1) and a right one
    // (law -0.9). x <= 1e-5 is the best first plane (two laws each side); S's tip left of it is
    // 1e-8 wide (ball 5e-9, below keep_radius), and the left cell's only other law is -1: 2 off.
    using V = Eigen::Vector2d;
    FirstMovePartition p = unit_square({{Eigen::RowVector2d::Zero(), -1, V::Zero()},
                                        {Eigen::RowVector2d::Zero(), -0.9, V::Zero()},
                                        {Eigen::RowVector2d::Zero(), 1, V::Zero()}});
    const auto region = [](std::vector<std::pair<V, double>> rows, const V& centre, double radius, int law) {
        rows.insert(rows.end(), {{V(1, 0), 1}, {V(-1, 0), 1}, {V(0, 1), 1}, {V(0, -1), 1}});  // the box
        return polygon(rows, centre, radius, law);
    };
    const double cut = 1e-5, slope = 1e-3;
    p.regions = {region({{V(0, 1), 0}, {V(1, 0), cut}}, V(-0.5, -0.5), 0.49, 0),  // B left
                 region({{V(0, 1), 0}, {V(-1, 0), -cut}}, V(0.5, -0.5), 0.49, 1),  // B right
                 region({{V(0, -1), 0}, {V(slope, -1), 0}, {V(1, 0), cut}}, V(-0.5, 0.5), 0.49, 0),  // U left
                 region({{V(slope, -1), 0}, {V(-1, 0), -cut}}, V(0.5, 0.5), 0.49, 1),  // U right
                 region({{V(0, -1), 0}, {V(-slope, 1), 0}}, V(0.9995, 4.99e-4), 4.9e-4, 2)};  // S
    const V tip(cut / 2, slope * cut / 4), above(cut / 2, slope * cut), below(cut / 2, -1e-8);
    TreeOptions opt;
    TreeStats dropped, split;
    const PointLocationTree old = build_tree(p, opt, &dropped);
    CHECK(dropped.thin_splits == 0);
    CHECK(old.locate(tip) == 0);  // the flaw thin_tol removes: S's tip served by -1
    opt.thin_tol = 1e-3;
    const PointLocationTree t = build_tree(p, opt, &split);
    CHECK(split.thin_splits >= 1);
    CHECK(split.forced_leaves == 0);
    CHECK(t.locate(tip) == 2);
    CHECK(t.locate(above) == 0);
    CHECK(t.locate(below) == 0);
    CHECK(t.locate(V(0.5, slope * 0.25)) == 2);
    CHECK(t.locate(V(0.5, 0.1)) == 1);
}

TEST_CASE("first-move partition: a region whose rows miss the box faces is clipped to the box") {
    // Slivers of c = 50 in 5 blocks reach up to 2.4 outside the box; here a region of the double
    // integrator loses its box rows, as such a sliver's list lacks them.
    const MpQP qp = load_mpqp(test::example("double_integrator_mpqp.json"));
    Partition part = solve_mpqp(qp, reference_oracle());
    const auto on_box = [&](const CriticalRegion& r, Eigen::Index i) {
        const Eigen::RowVectorXd g = r.G.row(i);
        Eigen::Index j = 0;
        if (std::abs(std::abs(g.cwiseAbs().maxCoeff(&j)) - 1) > 1e-12 || g.cwiseAbs().sum() > 1 + 1e-12) return false;
        return std::abs(r.w(i) - (g(j) > 0 ? qp.theta_box.hi(j) : -qp.theta_box.lo(j))) < 1e-12;
    };
    std::size_t k = 0;
    Eigen::Index removed = 0;
    for (; k < part.regions.size(); ++k) {
        CriticalRegion& r = part.regions[k];
        std::vector<Eigen::Index> keep;
        for (Eigen::Index i = 0; i < r.G.rows(); ++i)
            if (!on_box(r, i)) keep.push_back(i);
        removed = r.G.rows() - static_cast<Eigen::Index>(keep.size());
        if (removed == 0 || keep.size() < 2) continue;
        const Eigen::MatrixXd G = r.G(keep, Eigen::all);
        const Eigen::VectorXd w = r.w(keep);
        r.G = G;
        r.w = w;
        break;
    }
    REQUIRE(k < part.regions.size());
    const FirstMovePartition fm = first_move_partition(part, qp);
    REQUIRE(fm.regions.size() >= part.regions.size());
    const LawRegion& r = fm.regions[k];
    CHECK(r.G.rows() >= part.regions[k].G.rows() + 1);  // the box rows that bound it are back
    // Every vertex of the clipped region lies in the box.
    for (Eigen::Index i = 0; i < r.G.rows(); ++i)
        for (Eigen::Index j = i + 1; j < r.G.rows(); ++j) {
            Eigen::Matrix2d A;
            A << r.G.row(i), r.G.row(j);
            if (std::abs(A.determinant()) < 1e-9) continue;
            const Eigen::Vector2d v = A.partialPivLu().solve(Eigen::Vector2d(r.w(i), r.w(j)));
            if ((r.G * v - r.w).maxCoeff() > 1e-9) continue;
            CHECK((v - qp.theta_box.lo).minCoeff() >= -1e-9);
            CHECK((qp.theta_box.hi - v).minCoeff() >= -1e-9);
        }
}

TEST_CASE("tree: first move of the double integrator's partition at samples and region centres") {
    const MpQP qp = load_mpqp(test::example("double_integrator_mpqp.json"));
    const Partition part = solve_mpqp(qp, reference_oracle());
    const FirstMovePartition fm = first_move_partition(part, qp);
    const TreeOptions opt;
    TreeStats st;
    const PointLocationTree tree = build_tree(fm, opt, &st);
    CHECK(st.leaves == st.nodes + 1);
    CHECK(st.forced_leaves == 0);
    check_tree(qp, part, fm, tree, opt, 1e-9);
}

TEST_CASE("tree: where the QP is infeasible the tree has a leaf without a law") {
    // min 1/2 U^2 + theta U  s.t.  -1 <= U <= 1, U <= -theta: infeasible for theta > 1 (a
    // third of the box), where the neighbouring region's law would otherwise reach.
    MpQP qp;
    qp.H = Eigen::MatrixXd::Identity(1, 1);
    qp.f = Eigen::VectorXd::Zero(1);
    qp.F = Eigen::MatrixXd::Identity(1, 1);
    qp.A = (Eigen::MatrixXd(3, 1) << 1, -1, 1).finished();
    qp.b = (Eigen::VectorXd(3) << 1, 1, 0).finished();
    qp.S = (Eigen::MatrixXd(3, 1) << 0, 0, -1).finished();
    qp.theta_box.lo = Eigen::VectorXd::Constant(1, -2);
    qp.theta_box.hi = Eigen::VectorXd::Constant(1, 2);
    qp.theta_box.names = {"theta"};
    const Partition part = solve_mpqp(qp, reference_oracle());
    const FirstMovePartition fm = first_move_partition(part, qp);
    REQUIRE(fm.regions.size() == part.regions.size() + 1);  // one piece: theta >= 1
    CHECK(fm.regions.back().law == fm.no_law());
    const FirstMovePartition merged = merge_regions(fm, {});
    const TreeOptions opt;
    for (const FirstMovePartition* p : {&fm, &merged}) {
        TreeStats st;
        const PointLocationTree tree = build_tree(*p, opt, &st);
        CHECK(st.empty_leaves == 1);
        CHECK(tree.locate(Eigen::VectorXd::Constant(1, 1.5)) == -1);
        CHECK(tree.locate(Eigen::VectorXd::Constant(1, 0.999)) >= 0);
        check_tree(qp, part, *p, tree, opt, 1e-9);
    }
}

TEST_CASE("crane c = 5 (velocity rows on steps 1-10): merged and unmerged trees give the exact first move") {
    CraneProblem pb = test::paper_crane(5);
    pb.mpc.velocity_steps.clear();
    for (int k = 1; k <= 10; ++k) pb.mpc.velocity_steps.push_back(k);
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    const Partition part = solve_mpqp(qp, reference_oracle());
    const FirstMovePartition fm = first_move_partition(part, qp);
    MergeStats ms;
    const FirstMovePartition merged = merge_regions(fm, {}, &ms);
    CHECK(ms.after < ms.before);
    CHECK(ms.after + ms.merges == ms.before);
    // The quick refusal by vertex midpoints changes nothing: the LPs alone merge the same.
    MergeOptions lps_only;
    lps_only.quick_refusal = false;
    MergeStats ls;
    const FirstMovePartition by_lps = merge_regions(fm, lps_only, &ls);
    CHECK(ls.pairs_tested == ms.pairs_tested);
    REQUIRE(by_lps.regions.size() == merged.regions.size());
    for (std::size_t i = 0; i < merged.regions.size(); ++i) {
        CHECK(by_lps.regions[i].law == merged.regions[i].law);
        CHECK(by_lps.regions[i].G == merged.regions[i].G);
        CHECK(by_lps.regions[i].w == merged.regions[i].w);
    }
    TreeOptions opt;
    opt.u_min = pb.limits.u_min;
    opt.u_max = pb.limits.u_max;
    // 1e-9 of u_max: the laws' own rounding (50-digit KKT rounded to double) is ~1e-13 of it.
    const double tol = 1e-9 * pb.limits.u_max;
    for (const FirstMovePartition* p : {&fm, &merged}) {
        TreeStats st;
        const PointLocationTree tree = build_tree(*p, opt, &st);
        CHECK(st.leaves == st.nodes + 1);
        CHECK(st.depth < 100);
        check_tree(qp, part, *p, tree, opt, tol);
    }
}

TEST_CASE("tree: the same tree on one thread and on two (subtrees below depth 6 built in parallel)") {
    const CraneProblem pb = load_crane_problem(test::example("paper_crane_blocked.json"));
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    const FirstMovePartition fm = merge_regions(first_move_partition(solve_mpqp(qp, reference_oracle()), qp));
    TreeOptions opt;
    opt.u_min = pb.limits.u_min;
    opt.u_max = pb.limits.u_max;
    opt.threads = 1;
    const PointLocationTree one = build_tree(fm, opt);
    opt.threads = 2;
    const PointLocationTree two = build_tree(fm, opt);
    CHECK(one.depth > 6);  // deep enough to have been split into subtrees
    CHECK(one.root == two.root);
    REQUIRE(one.nodes.size() == two.nodes.size());
    for (std::size_t i = 0; i < one.nodes.size(); ++i) {
        CHECK(one.nodes[i].plane == two.nodes[i].plane);
        CHECK(one.nodes[i].child[0] == two.nodes[i].child[0]);
        CHECK(one.nodes[i].child[1] == two.nodes[i].child[1]);
    }
    REQUIRE(one.planes.size() == two.planes.size());
    for (std::size_t i = 0; i < one.planes.size(); ++i) {
        CHECK(one.planes[i].a == two.planes[i].a);
        CHECK(one.planes[i].b == two.planes[i].b);
    }
}

TEST_CASE("symmetry: the crane mpQP is odd exactly when its limits, box and rows are") {
    const CraneProblem pb = test::paper_crane(5);
    const MpQP qp = to_mpqp(build_crane_qp(pb), pb.domain);
    CHECK(is_odd(qp));
    CHECK(is_odd(load_mpqp(test::example("double_integrator_mpqp.json"))));
    CraneProblem lopsided = pb;
    lopsided.limits.u_min = -100;  // the force rows no longer pair up
    CHECK_FALSE(is_odd(to_mpqp(build_crane_qp(lopsided), lopsided.domain)));
    CraneProblem slow_back = pb;
    slow_back.limits.xdot_min = -1.0;
    CHECK_FALSE(is_odd(to_mpqp(build_crane_qp(slow_back), slow_back.domain)));
    MpQP shifted_box = qp;
    shifted_box.theta_box.lo(2) = std::nextafter(shifted_box.theta_box.lo(2), 0.0);  // one ulp
    CHECK_FALSE(is_odd(shifted_box));
    MpQP linear_term = qp;
    linear_term.f(0) = 1e-300;  // the cost is no longer even
    CHECK_FALSE(is_odd(linear_term));
    MpQP one_row = qp;
    one_row.S(3, 1) = std::nextafter(one_row.S(3, 1), 1e300);
    CHECK_FALSE(is_odd(one_row));
    // Rows in another order are the same constraint set.
    MpQP reordered = qp;
    reordered.A.row(0).swap(reordered.A.row(7));
    std::swap(reordered.b(0), reordered.b(7));
    reordered.S.row(0).swap(reordered.S.row(7));
    CHECK(is_odd(reordered));
    ReferenceLevels levels;
    levels.index = 3;
    levels.values = {-0.9, 0, 0.9};
    CHECK(is_odd(levels));
    levels.values = {-0.9, 0, 0.8};
    CHECK_FALSE(is_odd(levels));
}

TEST_CASE("symmetry: the half partition and its tree, mirrored, give the first move on the whole box") {
    const MpQP qp = load_mpqp(test::example("double_integrator_mpqp.json"));
    const Partition part = solve_mpqp(qp, reference_oracle());
    const FirstMovePartition fm = first_move_partition(part, qp);
    const int axis = mirror_axis(fm);
    const FirstMovePartition half = half_partition(fm, axis, Tolerances{});
    CHECK(half.box.lo(axis) == 0);
    CHECK(half.regions.size() < fm.regions.size());
    CHECK(half.laws.size() < fm.laws.size());
    const lp::Bounds bounds = poly::lp_bounds(half.box.lo, half.box.hi);
    std::vector<bool> used(half.laws.size(), false);
    for (const LawRegion& r : half.regions) {
        REQUIRE(r.law <= half.no_law());
        if (r.law < half.no_law()) used[static_cast<std::size_t>(r.law)] = true;
        // Inside the half, to clip_to_box's slack (bounding_box widens by lp_close_call).
        CHECK(poly::bounding_box(r.G, r.w, bounds).lo(axis) >= -(Tolerances{}.merge + Tolerances::lp_close_call));
    }
    CHECK(std::count(used.begin(), used.end(), false) == 0);  // no law without a region
    TreeOptions opt;
    opt.u_min = -1;
    opt.u_max = 1;
    const PointLocationTree tree = build_tree(half, opt);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-5, 5);
    int mirrored = 0;
    for (int s = 0; s < 5000; ++s) {
        Eigen::Vector2d th(u(rng), u(rng));
        const double sign = th(axis) < 0 ? -1 : 1;
        mirrored += sign < 0;
        const Eigen::Vector2d seen = sign * th;
        const int law = tree.locate(seen);
        INFO("theta = " << th.transpose());
        REQUIRE(law >= 0);
        const double u0 = sign * clamp(half.laws[static_cast<std::size_t>(law)].at(seen), opt);
        CHECK(u0 == Approx(solve_reference_qp(qp, th).U(0)).margin(1e-9));
    }
    CHECK(mirrored > 2000);
}
