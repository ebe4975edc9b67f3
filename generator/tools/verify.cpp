#include "tools/verify.hpp"

#include "core/error.hpp"
#include "tools/controller_dir.hpp"
#include "emit/emit.hpp"
#include "emit/render.hpp"
#include "lookup/merge.hpp"
#include "core/tolerances.hpp"
#include "reference/reference_qp.hpp"
#include "crane/scenario.hpp"
#include "crane/alpha.hpp"
#include "core/parallel.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

namespace empcc {

namespace {

enum class Kind { Compared, Infeasible, Failure };

struct PointResult {
    Kind kind = Kind::Failure;
    bool clamped = false;  // theta was outside the box: compared at the clamped theta
    double error = 0;
    std::string failure;
};

// The errors of the compared points, kept so that sets can be pooled for the percentile.
struct Outcome {
    VerifySet set;
    std::vector<double> errors;
};

double p999(std::vector<double> e) {
    if (e.empty()) return 0;
    const std::size_t rank = static_cast<std::size_t>(std::ceil(0.999 * static_cast<double>(e.size())));
    std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(rank - 1), e.end());
    return e[rank - 1];
}

// u0 where the MPC has no answer (infeasible QP, NaN or Inf theta): 0 clamped into the
// problem's force range (a generic mpQP's laws reach +-bound, which holds 0). From the problem,
// not the controller: an edited U_SAFE must not vouch for itself.
double expected_safe(const CraneProblem* pb) { return pb ? std::clamp(0.0, pb->limits.u_min, pb->limits.u_max) : 0.0; }

// rope_clamped: theta goes with a rope length outside the family's range, which it clamps (CLAMPED
// wherever theta is).
PointResult compare_point(const MpQP& qp, int status, double u0, const Eigen::VectorXd& theta,
                          const ReferenceLevels& levels, double u_safe, bool rope_clamped) {
    PointResult r;
    std::ostringstream msg;
    msg.precision(9);
    if (!theta.allFinite()) {  // the runtime's NONFINITE answer, exactly U_SAFE
        if (status == ControllerStatus::nonfinite && u0 == u_safe) {
            r.kind = Kind::Infeasible;
            return r;
        }
        msg << "theta is not finite, the controller returned status " << status << " and u0 = " << u0 << " (expected "
            << ControllerStatus::nonfinite << " and " << u_safe << ")";
        r.failure = msg.str();
        return r;
    }
    Eigen::VectorXd at = theta;
    if (status & ControllerStatus::clamped) {  // the MPC's answer at the nearest point of the problem's box
        r.clamped = true;
        const Eigen::VectorXd margin = 1e-6 * (qp.theta_box.hi - qp.theta_box.lo);
        if (!rope_clamped && ((theta - qp.theta_box.lo).array() > margin.array()).all() &&
            ((qp.theta_box.hi - theta).array() > margin.array()).all()) {
            msg << "the controller reported CLAMPED (status " << status << ") inside the problem's box";
            r.failure = msg.str();
            return r;
        }
        at = theta.cwiseMax(qp.theta_box.lo).cwiseMin(qp.theta_box.hi);
        status &= ~ControllerStatus::clamped;
    }
    const QpOutcome o = reference_oracle().solve(qp, levels.snap(at));
    if (o.status == QpStatus::Failed) {
        r.failure = "reference QP failed: " + o.message;
        return r;
    }
    if (o.status == QpStatus::Infeasible) {
        if (status == ControllerStatus::no_region && u0 == u_safe) {
            r.kind = Kind::Infeasible;
            return r;
        }
        msg << "the QP is infeasible, the controller returned status " << status << " and u0 = " << u0 << " (expected "
            << ControllerStatus::no_region << " and " << u_safe << ")";
        r.failure = msg.str();
        return r;
    }
    const double ref = o.solution.U(0);
    if (status != ControllerStatus::ok) {
        msg << "the QP is feasible (u0_ref = " << ref << "), the controller returned status " << status;
        r.failure = msg.str();
        return r;
    }
    r.kind = Kind::Compared;
    r.error = std::abs(u0 - ref);
    if (!std::isfinite(u0)) {
        r.kind = Kind::Failure;
        msg << "the controller returned u0 = " << u0;
        r.failure = msg.str();
    }
    return r;
}

// theta as the controller receives it, rounded here (not by the controller's process, whose
// answers are only data): a float controller takes float parameters, a q31 one fixed point in
// the formats the problem's box gives (fixed_format), saturated, NaN and Inf as they are. The
// exact law's gain reaches ~5e6 N per unit in slivers (c = 5), so rounding theta alone would
// move the exact u0 by ~0.3 N there: both sides are compared at the rounded theta.
std::vector<Eigen::VectorXd> as_received(const NativeController& c, const ParamBox& box,
                                         const std::vector<Eigen::VectorXd>& points) {
    if (c.real_double()) return points;
    const std::vector<int> frac = fixed_format(box, 1.0).theta_frac;
    std::vector<Eigen::VectorXd> out = points;
    for (Eigen::VectorXd& p : out)
        for (Eigen::Index i = 0; i < p.size(); ++i) {
            if (!std::isfinite(p(i))) continue;
            if (c.real() == "float") {
                p(i) = static_cast<double>(static_cast<float>(p(i)));
                continue;
            }
            const int f = frac[static_cast<std::size_t>(i)];  // round half up, saturated to int32_t
            const double x = std::clamp(std::floor(std::ldexp(p(i), f) + 0.5), -2147483648.0, 2147483647.0);
            p(i) = std::ldexp(x, -f);
        }
    return out;
}

Outcome compare(const MpQP& qp, const NativeController& c, const std::string& name,
                const std::vector<Eigen::VectorXd>& given, int threads, const ReferenceLevels& levels, double u_safe,
                bool rope_clamped = false) {
    const std::vector<Eigen::VectorXd> points = as_received(c, qp.theta_box, given);
    const std::vector<std::pair<int, double>> answers = c.eval_many(points);
    std::vector<PointResult> results(points.size());
    parallel(threads, points.size(), [&](std::size_t i) {
        results[i] = compare_point(qp, answers[i].first, answers[i].second, points[i], levels, u_safe, rope_clamped);
    });
    Outcome o;
    VerifySet& s = o.set;
    s.name = name;
    s.points = points.size();
    for (std::size_t i = 0; i < points.size(); ++i) {
        const PointResult& r = results[i];
        if (r.clamped) ++s.clamped;
        switch (r.kind) {
            case Kind::Compared:
                ++s.compared;
                o.errors.push_back(r.error);
                if (s.worst_theta.size() == 0 || r.error > s.max_error) {
                    s.max_error = r.error;
                    s.worst_theta = points[i];
                }
                break;
            case Kind::Infeasible:
                ++s.infeasible;
                break;
            case Kind::Failure:
                if (s.failures++ == 0) {
                    s.failure_theta = points[i];
                    s.failure = r.failure;
                }
                break;
        }
    }
    s.p999_error = p999(o.errors);
    return o;
}

// Both sides of a figure the controller was generated with, to the rounding of its real type.
void compare_setting(const std::string& what, double controller, double problem, bool real_double,
                     std::vector<std::string>& out) {
    const double tol = (real_double ? 1e-12 : 1e-6) * std::max(1.0, std::abs(problem));
    if (std::abs(controller - problem) <= tol) return;
    std::ostringstream m;
    m.precision(9);
    m << what << ": the controller has " << controller << ", the problem " << problem;
    out.push_back(m.str());
}

// The sets into rep.sets, and all of them together into rep.overall.
void pool(std::vector<Outcome>& outcomes, VerifyReport& rep) {
    VerifySet& all = rep.overall;
    all.name = "all";
    std::vector<double> errors;
    for (Outcome& o : outcomes) {
        const VerifySet& s = o.set;
        all.points += s.points;
        all.compared += s.compared;
        all.infeasible += s.infeasible;
        all.clamped += s.clamped;
        if (s.failures > 0 && all.failures == 0) {
            all.failure_theta = s.failure_theta;
            all.failure = s.name + ": " + s.failure;
        }
        all.failures += s.failures;
        if (s.compared > 0 && (all.worst_theta.size() == 0 || s.max_error > all.max_error)) {
            all.max_error = s.max_error;
            all.worst_theta = s.worst_theta;
        }
        errors.insert(errors.end(), o.errors.begin(), o.errors.end());
        rep.sets.push_back(std::move(o.set));
    }
    all.p999_error = p999(std::move(errors));
}

}  // namespace

std::vector<Eigen::VectorXd> hostile_points(const ParamBox& box) {
    const Eigen::VectorXd mid = (box.lo + box.hi) / 2, width = box.hi - box.lo;
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    std::vector<Eigen::VectorXd> out = {Eigen::VectorXd::Constant(mid.size(), nan), box.lo - width, box.hi + width};
    for (Eigen::Index i = 0; i < mid.size(); ++i)
        for (const double v : {nan, inf, -inf, 1e30, -1e30, box.lo(i) - width(i), box.hi(i) + width(i),
                               box.lo(i) - 1e-3 * width(i), box.hi(i) + 1e-3 * width(i)}) {
            Eigen::VectorXd p = mid;
            p(i) = v;
            out.push_back(p);
        }
    return out;
}

std::vector<std::string> setting_mismatches(const MpQP& qp, const CraneProblem* pb, const NativeController& c) {
    std::vector<std::string> out;
    const bool dbl = c.real_double();
    for (int i = 0; i < qp.n_params() && i < c.n_theta(); ++i) {
        const std::string name =
            "box of theta[" + std::to_string(i) + "] (" + qp.theta_box.names[static_cast<std::size_t>(i)] + ")";
        compare_setting(name + " lower", c.box_lo()(i), qp.theta_box.lo(i), dbl, out);
        compare_setting(name + " upper", c.box_hi()(i), qp.theta_box.hi(i), dbl, out);
    }
    if (!pb) return out;
    compare_setting("Ts", c.Ts(), pb->mpc.Ts, dbl, out);
    compare_setting("u_safe", c.u_safe(), expected_safe(pb), dbl, out);
    compare_setting("u_min", c.u_min(), pb->limits.u_min, dbl, out);
    compare_setting("u_max", c.u_max(), pb->limits.u_max, dbl, out);
    compare_setting("alpha", c.alpha(), solve_alpha(release_problem(*pb), pb->dx_max).alpha, dbl, out);
    return out;
}

double default_verify_tolerance(const MpQP& qp, const CraneProblem* pb, const Partition* partition, bool real_double) {
    double scale = 0;
    if (pb)
        scale = u_scale(pb->limits.u_min, pb->limits.u_max);
    else if (partition)
        scale = first_move_bound(first_move_partition(*partition, qp, partition->tolerances), qp.theta_box);
    else
        throw InputError("verify: a generic mpQP's tolerance needs its partition (the range of its laws)");
    return Tolerances{}.verify(real_double) * scale;
}

VerifySet compare_with_reference(const MpQP& qp, const NativeController& c, const std::string& name,
                                 const std::vector<Eigen::VectorXd>& points, int threads,
                                 const ReferenceLevels& levels) {
    return compare(qp, c, name, points, threads, levels, 0.0).set;
}

FacetPoints near_facet_points(const Partition& part, const ParamBox& box, double depth, int threads) {
    const lp::Bounds bounds = poly::lp_bounds(box.lo, box.hi);
    std::vector<FacetPoints> per_region(part.regions.size());
    parallel(threads, part.regions.size(), [&](std::size_t r) {
        const CriticalRegion& reg = part.regions[r];
        for (Eigen::Index f = 0; f < reg.G.rows(); ++f) {
            Eigen::VectorXd on_facet;
            if (!(poly::facet_centre(reg.G, reg.w, static_cast<int>(f), bounds, on_facet) > 0)) continue;
            const double gap = reg.w(f) - reg.G.row(f).dot(reg.center);  // >= the region's radius
            const Eigen::VectorXd p = on_facet + std::min(0.5, depth / gap) * (reg.center - on_facet);
            // An elongated sliver has far-away facets too, but every point in it is close to
            // its long sides.
            const bool thin = (reg.w - reg.G * p).minCoeff() < 0.5 * depth;
            (thin ? per_region[r].thin : per_region[r].inside).push_back(p);
        }
    });
    FacetPoints out;
    for (FacetPoints& p : per_region) {
        out.inside.insert(out.inside.end(), p.inside.begin(), p.inside.end());
        out.thin.insert(out.thin.end(), p.thin.begin(), p.thin.end());
    }
    return out;
}

std::vector<Eigen::VectorXd> closed_loop_points(const CraneProblem& pb, const Controller& controller, double alpha,
                                                int direction) {
    OperatorScript script = paper_jog_script();
    script.events.front().direction = direction;
    const Trajectory tr = simulate(nonlinear_plant(pb.crane), controller, [&](double t) { return script.w1(t, alpha); },
                                   Vec4::Zero(), {pb.mpc.Ts, script.t_end, 1e-3});
    std::vector<Eigen::VectorXd> out;
    for (std::size_t i = 0; i + 1 < tr.t.size(); i += static_cast<std::size_t>(tr.substeps))
        out.push_back(Eigen::Vector4d(tr.x[i](1), tr.x[i](2), tr.x[i](3), tr.w1[i]));
    return out;
}

VerifyReport verify_controller(const MpQP& qp, const CraneProblem* pb, const Partition* partition,
                               const NativeController& c, const VerifyOptions& opt) {
    if (c.n_theta() != qp.n_params())
        throw InputError("controller " + c.prefix() + " has " + std::to_string(c.n_theta()) +
                         " parameters, the problem " + std::to_string(qp.n_params()));
    const auto t0 = std::chrono::steady_clock::now();
    VerifyReport rep;
    rep.tol = opt.tol.value_or(default_verify_tolerance(qp, pb, partition, c.real_double()));
    rep.mismatches = setting_mismatches(qp, pb, c);
    std::vector<Outcome> outcomes;
    const auto run = [&](const std::string& name, const std::vector<Eigen::VectorXd>& points) {
        if (opt.progress) opt.progress(name, points.size());
        outcomes.push_back(compare(qp, c, name, points, opt.threads, opt.levels, expected_safe(pb)));
    };
    if (opt.samples > 0) run("random", random_points(qp.theta_box, opt.samples, opt.seed));
    run("outside, NaN", hostile_points(qp.theta_box));
    if (partition) {
        const double depth = opt.facet_depth * (qp.theta_box.hi - qp.theta_box.lo).maxCoeff();
        const FacetPoints points = near_facet_points(*partition, qp.theta_box, depth, opt.threads);
        run("near facets", points.inside);
        run("thin regions", points.thin);
    }
    if (pb) {
        const Controller in_loop = in_the_loop(c);
        std::vector<Eigen::VectorXd> jog[2];  // w1 = the alpha the controller's header gives the drive
        parallel(opt.threads, 2,
                 [&](std::size_t k) { jog[k] = closed_loop_points(*pb, in_loop, c.alpha(), k == 0 ? 1 : -1); });
        run("jog forward", jog[0]);
        run("jog backward", jog[1]);
    }

    pool(outcomes, rep);
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
}

namespace {

// Where two texts first differ: "line N".
std::string first_difference(const std::string& a, const std::string& b) {
    const std::size_t at = static_cast<std::size_t>(
        std::mismatch(a.begin(), a.begin() + std::min(a.size(), b.size()), b.begin()).first - a.begin());
    return "line " + std::to_string(std::count(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(at), '\n') + 1);
}

}  // namespace

Regeneration compare_with_regenerated(const LoadedProblem& problem, const Partition& partition,
                                      const NativeController& c, int threads) {
    // The reduced formulation's account is explore's, not made here: a marker line in its place,
    // which same_but_comment matches with any comment lines.
    static const std::string marker = render_doc("formulation_marker", {});
    GenerateOptions go;
    go.partition.threads = threads;
    go.prefix = c.prefix();
    go.real = parse_real(c.real());
    go.tables = parse_tables(c.tables());
    go.max_operations = c.max_operations();
    go.flash_budget = c.choice_budget();
    if (!c.formulation_file().empty()) go.formulation = {"formulation_marker"};
    go.formulation_hash = c.formulation_hash();
    go.formulation_file = std::filesystem::path(c.formulation_file()).filename().string();
    if (!problem.levels.active()) go.solved = &partition;
    Regeneration out;
    for (const bool symmetry : {true, false}) {
        go.symmetry = symmetry;
        const GenerateResult r = generate_controller(problem, go);
        std::string difference;
        for (const GeneratedFile& f : r.files) {
            // A family member's example and build files are the family's (emit_family).
            if (c.rope() && (f.name == "example_main.c" || f.name == "CMakeLists.txt")) continue;
            const auto have = c.files().find(f.name);
            if (have == c.files().end())
                difference = f.name + " is missing";
            else if (!same_but_comment(have->second, f.text, marker))
                difference = f.name + " differs at " + first_difference(have->second, f.text);
            if (!difference.empty()) break;
        }
        if (difference.empty()) {
            out.identical = true;
            return out;
        }
        if (out.difference.empty()) out.difference = difference;  // as generate's default (symmetry) makes it
        if (r.info.mirror_axis < 0) break;  // not odd: no other symmetry to try
    }
    return out;
}

namespace {

// NaN and +-Inf rope lengths must be answered NONFINITE with exactly U_SAFE (the family's C
// checks the rope before any member runs), whatever theta.
void check_nonfinite_rope(const NativeController& family, const Eigen::VectorXd& theta, double u_safe,
                          std::vector<std::string>& out) {
    for (const double l : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()}) {
        Eigen::VectorXd t(theta.size() + 1);
        t << theta, l;
        double u0 = 0;
        const int status = family.eval(t, u0);
        if (status == ControllerStatus::nonfinite && u0 == u_safe) continue;
        std::ostringstream m;
        m.precision(9);
        m << "rope length " << l << ": the family returned status " << status << " and u0 = " << u0 << " (expected "
          << ControllerStatus::nonfinite << " and " << u_safe << ")";
        out.push_back(m.str());
    }
}

// The family at rope length l, outside its range, judged as member k at the clamped length.
Outcome outside_range(const LoadedProblem& member_problem, const NativeController& member, double l,
                      const std::string& name, std::size_t samples, std::uint64_t seed, int threads, double u_safe,
                      std::vector<std::string>& mismatches) {
    const MpQP& qp = member_problem.mpqp;
    Outcome o = compare(qp, member.at_rope(l), name, random_points(qp.theta_box, samples, seed), threads,
                        member_problem.levels, u_safe, true);
    if (o.set.clamped != o.set.points)
        mismatches.push_back(name + ": " + std::to_string(o.set.points - o.set.clamped) + " of " +
                             std::to_string(o.set.points) + " points not reported CLAMPED");
    return o;
}

}  // namespace

VerifyReport verify_rope_input(const NativeController& family, const CraneProblem& file, const LoadedProblem& first,
                               const LoadedProblem& last, double tol, const VerifyOptions& opt) {
    if (!family.family() || !file.hoist) throw std::logic_error("verify_rope_input: a family and a hoist");
    const auto t0 = std::chrono::steady_clock::now();
    VerifyReport rep;
    rep.tol = tol;
    const HoistSettings& h = *file.hoist;
    const int r = family.n_theta() - 1;
    compare_setting("rope range lower", family.box_lo()(r), h.l_min, family.real_double(), rep.mismatches);
    compare_setting("rope range upper", family.box_hi()(r), h.l_max, family.real_double(), rep.mismatches);
    const double u_safe = expected_safe(&file);
    const NativeController lo = family.member(0), hi = family.member(family.members().size() - 1);
    check_nonfinite_rope(family, (lo.box_lo() + lo.box_hi()) / 2, u_safe, rep.mismatches);
    std::vector<Outcome> outcomes;
    const std::size_t n = opt.samples;
    if (opt.progress) opt.progress("rope below l_min, above l_max", 2 * n);
    outcomes.push_back(
        outside_range(first, lo, h.l_min / 2, "rope below", n, opt.seed, opt.threads, u_safe, rep.mismatches));
    outcomes.push_back(
        outside_range(last, hi, 2 * h.l_max, "rope above", n, opt.seed + 1, opt.threads, u_safe, rep.mismatches));
    pool(outcomes, rep);
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return rep;
}

std::vector<HoistingRuns> family_hoisting_runs(const CraneProblem& file, const NativeController& family,
                                               int threads) {
    if (!family.family() || !file.hoist) throw std::logic_error("family_hoisting_runs: a family and a hoist");
    const ControllerSpec tested{"explicit", {}, std::nullopt, [&family] { return rope_in_the_loop(family); },
                                [&family](double l) { return family.alpha_at(l); }};
    return {hoisting_runs(file, true, {tested}, threads), hoisting_runs(file, false, {tested}, threads)};
}

std::vector<RopeCheck> family_rope_checks(const CraneProblem& file, const NativeController& family, std::size_t n,
                                          const RopeTargets& targets,
                                          const std::function<void(const RopeCheck&)>& done) {
    if (!family.family() || !file.hoist) throw std::logic_error("family_rope_checks: a family and a hoist");
    RopeGrid grid;
    for (const LoadedMember& m : family.members()) grid.lengths.push_back(m.l);
    const RopeController loop = rope_in_the_loop(family);
    const auto alpha = [&family](double l) { return family.alpha_at(l); };
    std::vector<RopeCheck> out;
    for (const double l : check_lengths(grid, file.hoist->l_min, file.hoist->l_max, n)) {
        // A grid midpoint among the spread lengths (the grid as the C holds it: float, 1e-7).
        if (!out.empty() && l - out.back().l <= 1e-6 * l) continue;
        out.push_back(check_length(file, l, loop, alpha, targets));
        if (done) done(out.back());
    }
    return out;
}

}  // namespace empcc
