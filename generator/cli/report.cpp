#include "cli/report.hpp"

#include "core/text.hpp"
#include "explore/candidates.hpp"

#include <cmath>
#include <cstdio>

namespace empcc::cli {

void print_crane_summary(const CraneProblem& pb) {
    const LinearModel lin = linearise(pb.crane);
    const DiscreteModel d = discretise_zoh(lin, pb.mpc.Ts);
    const auto& c = pb.crane;
    std::printf("crane file      %s\n", pb.source.c_str());
    std::printf("crane           mC = %g kg, mp = %g kg, l = %g m, Cc = %g N s/m, Cp = %g N m s/rad, g = %g m/s^2\n",
                c.mC, c.mp, c.l, c.Cc, c.Cp, c.g);
    std::printf("limits          u in [%g, %g] N, cart velocity in [%g, %g] m/s\n", pb.limits.u_min, pb.limits.u_max,
                pb.limits.xdot_min, pb.limits.xdot_max);
    const std::string moves = static_cast<int>(pb.mpc.blocks.size()) == pb.mpc.c
                                  ? "no move blocking"
                                  : "the moves in " + std::to_string(pb.mpc.blocks.size()) + " blocks";
    std::printf("MPC             Ts = %g s, p = %d, c = %d, %s, tail %s, lambda2 = %g, lambda_u = %g\n", pb.mpc.Ts,
                pb.mpc.p, pb.mpc.c, moves.c_str(), pb.mpc.tail == Tail::Zero ? "zero" : "hold", pb.mpc.lambda2,
                pb.mpc.lambda_u);
    std::printf("                reference %s\n", pb.mpc.reference == ReferenceHandling::Continuous
                                                      ? "continuous (w1 anywhere in its box)"
                                                      : "operator (w1 only 0 and +-alpha: one table per value)");
    std::printf("                cart-velocity limit on %zu of %d prediction steps; dx_max = %g m\n",
                pb.mpc.velocity_steps.size(), pb.mpc.p, pb.dx_max);
    std::printf("pendulum        natural period %.6g s (linear model, undamped)\n", pendulum_period(c));
    const Eigen::EigenSolver<Mat4> es(d.Ad);
    std::printf("discrete poles ");
    for (int i = 0; i < 4; ++i) {
        const auto z = es.eigenvalues()(i);
        std::printf(" %.9g%+.9gi", z.real(), z.imag());
    }
    std::printf("\n                (|z| = ");
    for (int i = 0; i < 4; ++i) std::printf("%s%.9g", i ? ", " : "", std::abs(es.eigenvalues()(i)));
    std::printf(")\n");
}

void print_dimensions(const MpQP& qp) {
    std::printf("mpQP            %d variables, %d constraint rows, %d parameters\n", qp.n_vars(), qp.n_rows(),
                qp.n_params());
    std::printf("parameter box  ");
    for (int i = 0; i < qp.n_params(); ++i)
        std::printf(" %s in [%g, %g]%s", qp.theta_box.names[i].c_str(), qp.theta_box.lo(i), qp.theta_box.hi(i),
                    i + 1 < qp.n_params() ? "," : "\n");
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(qp.H);
    const Eigen::VectorXd ev = es.eigenvalues();
    std::printf("Hessian         eigenvalues in [%.3g, %.3g], condition number %.3g\n", ev.minCoeff(), ev.maxCoeff(),
                ev.maxCoeff() / ev.minCoeff());
}

void print_qp_solution(const MpQP& qp, const Eigen::VectorXd& theta, const QPSolution& s) {
    std::printf("theta           ");
    for (Eigen::Index i = 0; i < theta.size(); ++i)
        std::printf("%s%s = %.9g", i ? ", " : "", qp.theta_box.names[i].c_str(), theta(i));
    std::printf("\nu0              %.9g\n", s.U(0));
    std::printf("objective       %.9g\n", s.objective);
    std::printf("active set      %zu rows:", s.active.size());
    for (int r : s.active) std::printf(" %s", qp.row_names[r].c_str());
    std::printf("\nKKT residual    %.3g (stationarity %.3g, primal %.3g, complementarity %.3g)\n", s.kkt_residual(),
                s.stationarity, s.primal, s.complementarity);
    std::printf("U              ");
    for (Eigen::Index i = 0; i < s.U.size(); ++i) std::printf(" %.9g", s.U(i));
    std::printf("\n");
}

namespace {

// Row names as ranges: u_min@U0 u_min@U1 u_min@U2 -> u_min@U0..2.
std::string compress_rows(const std::vector<std::string>& names) {
    auto split = [](const std::string& n) {
        const size_t d = n.find_last_not_of("0123456789") + 1;
        return std::pair{n.substr(0, d), d < n.size() ? std::stol(n.substr(d)) : -1L};
    };
    std::string out;
    for (size_t i = 0; i < names.size();) {
        const auto [stem, first] = split(names[i]);
        size_t j = i + 1;
        while (first >= 0 && j < names.size() && split(names[j]) == std::pair{stem, first + long(j - i)}) ++j;
        out += " " + names[i] + (j - i > 1 ? ".." + std::to_string(first + long(j - i) - 1) : "");
        i = j;
    }
    return out;
}

}  // namespace

void print_alpha_table(const ReleaseProblem& rp, int points) {
    std::printf("\ndx_max -> alpha (monotone; above the last row alpha = xdot_max)\n%-12s %s\n", "dx_max [m]",
                "alpha [m/s]");
    for (const AlphaTableEntry& e : alpha_table(rp, points)) std::printf("%-12.9g %.9g\n", e.dx_max, e.alpha);
}

void print_study(const CraneProblem& pb, double dx_max) {
    const std::vector<ModellingChoice> rows = modelling_choice_study(pb, dx_max);
    std::printf("\nmodelling choices at dx_max = %g m (one change at a time)\n", dx_max);
    for (const ModellingChoice& r : rows)
        std::printf("  %-11.9g %+.2e  %s\n", r.alpha, r.alpha - rows.front().alpha, r.name.c_str());
}

void print_closed_loop(const CraneProblem& pb, const ReleaseProblem& rp, double alpha) {
    std::fflush(stdout);  // the runs take minutes at c = 50: show the rest first
    const JogScenario jog{alpha};
    const ClosedLoopCheck c = closed_loop_check(pb, rp, jog);
    std::printf("\nclosed loop     jog w1 = %.9g m/s on [%g, %g) s, run to %g s; online MPC every %g s, RK4 1 ms\n",
                alpha, jog.t_press, jog.t_release, jog.t_end, pb.mpc.Ts);
    std::printf("                overshoot after release: predicted (18) %.6f m\n", c.predicted);
    for (const auto& [name, o] : {std::pair{"linear", c.linear}, std::pair{"nonlinear", c.nonlinear}})
        std::printf(
            "  %-13s max %.6f m, final %.6f m; release state xdot = %.6f m/s, theta = %.3g rad, "
            "thetadot = %.3g rad/s\n",
            name, o.max, o.final, o.x_release(1), o.x_release(2), o.x_release(3));
}

void print_alpha_result(const CraneProblem& pb, const ReleaseProblem& rp, const AlphaResult& r, double dx_max,
                        bool from_option) {
    std::printf("crane file      %s\n", pb.source.c_str());
    std::printf("dx_max          %.9g m%s\n", dx_max, from_option ? " (--dx-max)" : "");
    std::printf("alpha           %.9g m/s\n", r.alpha);
    std::printf("overshoot       %.9g m predicted at alpha (18), peak at step %d of %d\n", r.at_alpha.max,
                r.at_alpha.peak_step, pb.mpc.p);
    if (!r.warning.empty()) std::printf("warning         %s\n", r.warning.c_str());
    if (r.limit_active)
        std::printf("limit           active (alpha = xdot_max = %g m/s would overshoot %.9g m)\n", rp.xdot_max,
                    r.reachable);
    else
        std::printf("limit           inactive: alpha = xdot_max overshoots only %.9g m\n", r.reachable);
    std::printf("active rows     %zu at the release state:%s\n", r.active_rows.size(),
                compress_rows(r.active_rows).c_str());
    std::printf("bracketing      alpha = %.12g m/s, f = %.3g m, %d reference QP solves\n", r.bracketing.alpha,
                r.bracketing.f, r.bracketing.evaluations);
    std::printf(
        "Ipopt           alpha = %.12g m/s, %s, %d iterations, complementarity %.3g (eps %.0e), "
        "overshoot %.12g m\n",
        r.ipopt.alpha, r.ipopt.status.c_str(), r.ipopt.iterations, r.ipopt.complementarity, r.ipopt.eps,
        r.ipopt.overshoot);
    std::printf("agreement       |Ipopt - bracketing| = %.2g m/s\n", std::abs(r.ipopt.alpha - r.bracketing.alpha));
}

void print_partition_summary(const std::string& file, const MpQP& qp, const Partition& part, double min_radius,
                             int threads) {
    const PartitionSummary s = summarize(part);
    std::printf("problem         %s: %d variables, %d rows, %d parameters\n", file.c_str(), qp.n_vars(), qp.n_rows(),
                qp.n_params());
    std::printf("regions         %zu (full-dimensional, Chebyshev radius > %g)\n", s.regions, min_radius);
    std::printf("first-move laws %zu distinct; %zu regions with a constant (saturated) first move\n", s.first_move_laws,
                s.constant_first_move);
    std::printf("facets          max %zu per region, mean %.1f\n", s.max_facets, s.mean_facets);
    std::printf("radii           min %.3g, median %.3g\n", s.min_radius, s.median_radius);
    std::printf(
        "exploration     %zu QPs across facets, %zu candidates not full-dimensional, %zu facets on the"
        " infeasible boundary, %zu unresolved\n",
        part.fallback_solves, part.rejected_candidates, part.infeasible_facets, part.unresolved.size());
    std::printf(
        "degeneracy      %zu regions dropped as copies of another active set's region, %zu same-law"
        " partial overlaps kept\n",
        part.duplicate_regions, part.overlapping_regions);
    std::printf("time            %.2f s (%.0f regions/s, %d threads)\n", part.seconds,
                static_cast<double>(s.regions) / std::max(part.seconds, 1e-9), threads);
}

void print_certificate(const CertifiedPartition& cp) {
    const CoverageCertificate& c = cp.certificate;
    if (cp.repairs > 0)
        std::printf(
            "repair          %d exploration round(s) from the regions the certificate found missing: "
            "%zu regions added\n",
            cp.repairs, cp.repaired_regions);
    std::printf(
        "certificate     %zu facets: %zu covered across (%zu only by several regions), %zu on the "
        "feasibility boundary, %zu uncovered (%zu of them with a region missing across), %zu "
        "undecided; %zu overlapping facet pairs (%zu more thinner than %g, %zu more with the same "
        "optimiser, within %.1e); %zu region(s) at the probe point (%.2f s)\n",
        c.facets, c.covered, c.facet_to_facet_failures, c.feasibility_boundary, c.uncovered, c.missing, c.undecided,
        c.overlapping_facets, c.thin_overlaps, cp.partition.tolerances.thin_overlap, c.same_optimiser_overlaps,
        c.same_optimiser_gap, c.multiplicity, c.seconds);
    if (!c.holes.empty())
        std::printf("                first hole at theta = (%s), on facet %d of region %zu\n",
                    join(c.holes[0].point).c_str(), c.holes[0].facet, c.holes[0].region);
}

void print_generate_result(const std::string& file, const GenerateResult& r, const GenerateReport& opt) {
    const GeneratedInfo& info = r.info;
    const TreeStats& ts = r.tree_stats;
    std::printf("problem         %s (%s)\n", file.c_str(), info.input_hash.c_str());
    if (info.jog) std::printf("alpha           %.9g m/s for dx_max = %g m\n", info.alpha, info.dx_max);
    if (!info.alpha_warning.empty()) std::printf("warning         alpha: %s\n", info.alpha_warning.c_str());
    std::printf("regions         %zu critical regions, %zu first-move laws (%s %.1f s)\n", r.partition.regions.size(),
                r.first_move.laws.size(), opt.partition.empty() ? "solved and certified in" : "read from --partition,",
                r.solve_seconds);
    if (info.mirror_axis >= 0)
        std::printf(
            "symmetry        odd, u0(-theta) = -u0(theta): the tables cover theta[%d] >= 0, mirrored at run time\n",
            info.mirror_axis);
    std::printf("merged          %zu regions after %zu merges (%zu neighbour pairs tested, %.1f s)",
                info.merged_regions, r.merge.merges, r.merge.pairs_tested, r.merge.seconds);
    if (r.infeasible_pieces > 0) std::printf("; %zu pieces of the box where the QP is infeasible", r.infeasible_pieces);
    std::printf("\n");
    if (r.info.tables_option != tables_name(Tables::Lattice))
        std::printf(
            "tree            %zu nodes, %zu leaves (%zu without a region, %zu forced, %zu of agreeing laws: "
            "gap %.2g <= %.2g), %zu planes; %zu thin parts split out (> %.2g off the leaf's law); depth %d "
            "worst, %.2f mean over the box (%.1f s); %zu bytes of flash, %zu operations per call at most\n",
            ts.nodes, ts.leaves, ts.empty_leaves, ts.forced_leaves, ts.agreed_leaves, ts.agree_gap,
            r.tree_options.agree_tol, ts.planes, ts.thin_splits, r.tree_options.thin_tol, ts.depth, ts.mean_depth,
            ts.seconds, r.tree_bytes.total(), r.tree_worst.operations());
    const LatticeStats& ls = r.lattice_stats;
    if (r.lattice_built)
        std::printf(
            "lattice         %zu terms over %zu laws, %zu law indices, %zu facets of the feasible set; %zu LPs, "
            "%zu splits, checked at %zu points (max |error| %.2g) (%.1f s); %zu bytes of flash, %zu operations "
            "per call\n",
            ls.terms, r.lattice.laws_used(), ls.entries, r.facets.size(), ls.lps, ls.splits, r.lattice_check.points,
            r.lattice_check.max_error, ls.seconds, r.lattice_bytes.total(), r.lattice_worst.operations());
    else if (!r.lattice_refused.empty())
        std::printf("lattice         none: %s\n", r.lattice_refused.c_str());
    std::printf("tables          %s (--tables %s%s)\n", r.emitted_lattice ? "the lattice" : "the tree",
                r.info.tables_option.c_str(),
                r.info.max_operations ? (", at most " + std::to_string(r.info.max_operations) + " operations").c_str()
                                      : "");
    const CodeBytes code = code_bytes(parse_real(opt.real), static_cast<std::size_t>(info.box.lo.size()),
                                      parse_target(opt.target), r.emitted_lattice);
    std::printf(
        "flash           %zu bytes on %s: tables %zu (planes %zu, %s %zu, laws %zu, box %zu; %s, %s indices) "
        "+ code %zu (%s)\n",
        r.bytes.total(), opt.target.c_str(), r.bytes.tables(), r.bytes.planes,
        r.emitted_lattice ? "terms" : "nodes", r.bytes.nodes, r.bytes.laws,
        r.bytes.other, opt.real.c_str(), r.bytes.index_bytes == 4 ? "32-bit" : "16-bit", r.bytes.code,
        code.basis.c_str());
    std::printf("written        ");
    for (const GeneratedFile& f : r.files) std::printf(" %s", f.name.c_str());
    std::printf(" in %s\n", opt.output.c_str());
}

void print_budget_choice(const BudgetedController& b, const std::string& explore_dir) {
    const CandidateResult& c = b.chosen();
    const ExploreResult& e = b.exploration;
    const Fidelity& f = c.fidelity;
    std::size_t fits = 0;
    for (const CandidateResult& r : e.candidates)
        fits += r.status == CandidateStatus::Generated && r.flash <= e.flash_budget;
    if (c.candidate.as_written()) {
        std::printf("formulation     the file's own: %zu bytes of flash on %s fit the budget of %zu\n", c.flash,
                    target_name(e.target), e.flash_budget);
        std::printf("exploration     %s/explore.md\n", explore_dir.c_str());
        return;
    }
    std::printf("formulation     %s, the closest to the full MPC of %zu candidates within %zu bytes%s: %s\n",
                c.candidate.name.c_str(), fits, e.flash_budget, e.chosen_fits ? "" : " (OUTSIDE THE FIT)",
                c.description.c_str());
    std::printf(
        "fidelity        overshoot gap %.3g m (paper jog %.3g nominal, %.3g with errors), |u - u_full| "
        "max %.3g N, RMS %.3g N, sway while pressed %.3g rad (full MPC %.3g), residual sway %.3g rad (full MPC %.3g)\n",
        f.overshoot_gap, f.jog_gap_nominal, f.jog_gap_errors, f.du_max, f.du_rms, f.sway_jog, e.reference.sway_jog,
        f.residual_sway, e.reference.residual_sway);
    for (const FitBound& fb : candidate_bounds(e, c)) std::printf("fit             %s\n", fb.describe().c_str());
    std::printf("deciding bound  %s\n", deciding_bound(candidate_bounds(e, c)).name.c_str());
    std::printf("exploration     %s/explore.md (table of every candidate)\n", explore_dir.c_str());
}

void print_verify_report(const std::string& file, const std::string& dir, const NativeController& ctl,
                         const Partition& part, const VerifyReport& rep, const std::string& partition_file,
                         bool tol_given, int threads, std::uint64_t seed) {
    std::printf("controller      %s: %s_mpc (%s), u0 in [%g, %g]; generated from %s (%s)\n", dir.c_str(),
                ctl.prefix().c_str(), ctl.real().c_str(), ctl.u_min(), ctl.u_max(), file.c_str(),
                ctl.input_hash().c_str());
    std::printf(
        "reference       the exact online QP (CGAL) at every point; facet points from %zu regions (%s); "
        "random points of seed %llu (--seed)\n",
        part.regions.size(), partition_file.empty() ? "solved here" : partition_file.c_str(),
        static_cast<unsigned long long>(seed));
    if (tol_given)
        std::printf("tolerance       %.3g (--tol)\n", rep.tol);
    else
        std::printf("tolerance       %.3g (%g u_max, %s)\n", rep.tol, Tolerances{}.verify(ctl.real_double()),
                    ctl.real().c_str());
    print_verify_sets(rep, threads);
}

void print_verify_sets(const VerifyReport& rep, int threads) {
    for (const std::string& m : rep.mismatches) std::printf("mismatch        %s  FAILED\n", m.c_str());
    std::printf("\n%-13s %8s %8s %10s %7s %8s %11s %11s  %s\n", "set", "points", "compared", "infeasible", "clamped",
                "failures", "max |du0|", "99.9% |du0|", "worst theta");
    const auto row = [&rep](const VerifySet& s) {
        std::printf("%-13s %8zu %8zu %10zu %7zu %8zu %11.3g %11.3g  %s%s\n", s.name.c_str(), s.points, s.compared,
                    s.infeasible, s.clamped, s.failures, s.max_error, s.p999_error, join(s.worst_theta).c_str(),
                    s.passed(rep.tol) ? "" : "  FAILED");
    };
    for (const VerifySet& s : rep.sets) row(s);
    row(rep.overall);
    std::printf("\ntime            %.1f s (%d threads)\n", rep.seconds, threads);
    if (!rep.overall.failure.empty())
        std::printf("first failure   %s at theta = (%s)\n", rep.overall.failure.c_str(),
                    join(rep.overall.failure_theta).c_str());
}

void print_hoisting_runs(const std::vector<HoistingRuns>& runs, const CraneProblem& pb) {
    const HoistSettings& h = *pb.hoist;
    std::printf(
        "\nhoisting        the jog while the rope travels %.4g <-> %.4g m at %.3g m/s, the family beside the MPC "
        "re-formed at l(t) every sample, the one frozen at %.4g m and ZV scheduled on l(t) (targets: overshoot "
        "within 0.03 m of the re-formed MPC's, residual sway within its + 0.002 rad and below ZV's)\n",
        h.l_min, h.l_max, h.v_max, pb.crane.l);
    std::printf("%-9s %-12s %9s %10s\n", "run", "controller", "overshoot", "res. sway");
    for (const HoistingRuns& r : runs) {
        for (const ScenarioRun& run : r.runs)
            std::printf("%-9s %-12s %9.4f %10.5f\n", r.lowering ? "lowering" : "raising", run.controller.c_str(),
                        run.metrics.largest_travel(), run.metrics.residual_sway);
        const std::string missed = r.missed(2);
        std::printf("targets         %s: %s\n", r.lowering ? "lowering" : "raising",
                    missed.empty() ? "met" : ("TARGETS MISSED: " + missed + " (reported, not a verify failure)").c_str());
    }
}

void print_rope_checks(const std::vector<RopeCheck>& checks, const RopeTargets& t) {
    std::printf(
        "\nclosed loop     the paper's jog at %zu fixed rope lengths, the family in the loop with its alpha(l), "
        "against the full MPC designed at each length (targets: overshoot within %.3g m of the full MPC's and at "
        "most dx_max + %.3g m, residual sway within %.3g rad, limits within %.3g of the full MPC's excess)\n",
        checks.size(), t.overshoot_gap, t.overshoot_over, t.residual_sway, t.limit_fraction);
    std::printf("%-9s %9s %9s %10s %10s %9s %9s %9s %9s  %s\n", "l [m]", "overshoot", "full MPC", "res. sway",
                "full MPC", "force ex.", "full MPC", "vel. ex.", "full MPC", "verdict");
    std::string missed;
    for (const RopeCheck& c : checks) {
        std::printf("%-9.4g %9.4f %9.4f %10.5f %10.5f %9.3g %9.3g %9.3g %9.3g  %s\n", c.l, c.overshoot,
                    c.full_overshoot, c.scheduled.residual_sway, c.full.residual_sway, c.scheduled.force_excess,
                    c.full.force_excess, c.scheduled.velocity_excess, c.full.velocity_excess,
                    c.ok ? "ok" : c.failed.c_str());
        char l[32];
        std::snprintf(l, sizeof l, "%.4g", c.l);
        if (!c.ok) missed += (missed.empty() ? "" : ", ") + std::string(l);
    }
    if (missed.empty())
        std::printf("targets         met at all %zu lengths\n", checks.size());
    else
        std::printf(
            "targets         TARGETS MISSED at l = %s m (reported, not a verify failure: a closed-loop "
            "account, as a reduced formulation's fit to the full MPC)\n",
            missed.c_str());
}

// The closed loop of a reduced formulation's controller against the full MPC of the input file.
void print_fidelity(const LoadedProblem& full, const FidelityReport& f) {
    const Fidelity& c = f.controller;
    std::printf(
        "\nfull MPC        %s (online, nonlinear crane): %zu runs, the operator scripts on the "
        "nominal plant and on one with parameter errors\n",
        full.path.c_str(), f.runs);
    std::printf(
        "overshoot       at most %.3g m from the full MPC's after a release (paper jog: %.3g m nominal, "
        "%.3g m with errors); the full MPC's largest %.3g m\n",
        c.overshoot_gap, c.jog_gap_nominal, c.jog_gap_errors, f.reference.overshoot);
    std::printf("force           |u - u_full| at most %.3g N, RMS %.3g N\n", c.du_max, c.du_rms);
    std::printf("sway            residual %.3g rad (full MPC %.3g), while pressed %.3g rad (full MPC %.3g)\n",
                c.residual_sway, f.reference.residual_sway, c.sway_jog, f.reference.sway_jog);
    std::printf(
        "limits          force exceeded by %.3g N, cart velocity by %.3g m/s (full MPC %.3g N, %.3g m/s; beyond it "
        "on the same run %.3g N, %.3g m/s)\n",
        c.force_excess, c.velocity_excess, f.reference.force_excess, f.reference.velocity_excess, c.force_excess_gap,
        c.velocity_excess_gap);
    const std::vector<FitBound> bounds = fit_bounds(c, full.crane, f.run_names);
    for (const FitBound& b : bounds) std::printf("fit             %s\n", b.describe().c_str());
    std::printf("deciding bound  %s; %s\n", deciding_bound(bounds).name.c_str(),
                all_kept(bounds) ? "every bound of the fit kept" : "OUTSIDE THE FIT (reported, not a verify failure)");
}

void print_sample_check(const SampleCheck& c, double tol) {
    std::printf(
        "sampled check   %zu samples (%zu decided by the exact QP, the others by the fast QP and the law's KKT "
        "residual): %zu infeasible, %zu not located, %zu laws off by more than %.3g; max |U - U_ref| = %.3g\n",
        c.samples, c.exact, c.infeasible, c.not_located, c.mismatched, tol, c.max_error);
}

void print_regeneration(const Regeneration& regen, const std::string& file, const std::string& aside) {
    if (regen.identical)
        std::printf("regenerated     identical: the files are byte for byte what empcc %s generates from %s%s\n",
                    generator_version, file.c_str(), aside.c_str());
    else
        std::printf("regenerated     differs: %s (not what empcc %s generates from %s; judged by behaviour alone)\n",
                    regen.difference.c_str(), generator_version, file.c_str());
}

void print_explore_choice(const LoadedProblem& lp, const ExploreResult& res) {
    if (res.chosen < 0) {
        std::printf("chosen          none: %s\n", no_fit_message(lp, res).c_str());
        return;
    }
    const CandidateResult& c = res.candidates[static_cast<std::size_t>(res.chosen)];
    std::printf("chosen          %s: %s\n", c.candidate.name.c_str(), c.description.c_str());
    if (res.chosen_fits)
        std::printf("deciding bound  %s\n", deciding_bound(candidate_bounds(res, c)).describe().c_str());
    else
        std::printf("warning         OUTSIDE THE FIT: %s\n", no_fit_message(lp, res).c_str());
}

}  // namespace empcc::cli
