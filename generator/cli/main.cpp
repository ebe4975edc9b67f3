// empcc command-line tool: a thin layer over the library. Exit codes: 0 success,
// 1 usage error, 2 bad input file or value, 3 numerical failure.
#include "empcc/config.hpp"
#include "empcc/error.hpp"
#include "empcc/model.hpp"
#include "empcc/qp.hpp"
#include "empcc/reference_qp.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

using namespace empcc;

namespace {

constexpr int exit_input = 2, exit_numerical = 3;

// The problem behind FILE, in mpQP form, with a human summary of where it came from.
struct LoadedProblem {
    ProblemKind kind;
    CraneProblem crane;
    MpQP mpqp;
};

LoadedProblem load_problem(const std::string& path) {
    LoadedProblem lp;
    lp.kind = detect_problem_kind(path);
    if (lp.kind == ProblemKind::Crane) {
        lp.crane = load_crane_problem(path);
        lp.mpqp = to_mpqp(build_crane_qp(lp.crane), lp.crane.domain);
    } else {
        lp.mpqp = load_mpqp(path);
        if (Eigen::LLT<Eigen::MatrixXd>(lp.mpqp.H).info() != Eigen::Success)
            throw InputError(path + ": H: must be positive definite");
    }
    return lp;
}

Eigen::VectorXd parse_theta(const std::string& text, const ParamBox& box) {
    std::vector<double> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        size_t used = 0;
        double x = 0;
        try {
            x = std::stod(item, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used == 0 || used != item.size() || !std::isfinite(x))
            throw InputError("--theta: '" + item + "' is not a finite number");
        v.push_back(x);
    }
    if (v.size() != static_cast<size_t>(box.lo.size()))
        throw InputError("--theta = " + text + ": expected " + std::to_string(box.lo.size()) +
                         " comma-separated values (" + [&] {
                             std::string s;
                             for (const auto& n : box.names) s += (s.empty() ? "" : ", ") + n;
                             return s;
                         }() + ")");
    return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

void print_crane_summary(const CraneProblem& pb, const MpQP& qp) {
    const LinearModel lin = linearise(pb.crane);
    const DiscreteModel d = discretise_zoh(lin, pb.mpc.Ts);
    const auto& c = pb.crane;
    std::printf("crane file      %s\n", pb.source.c_str());
    std::printf("crane           mC = %g kg, mp = %g kg, l = %g m, Cc = %g N s/m, Cp = %g N m s/rad, g = %g m/s^2\n",
                c.mC, c.mp, c.l, c.Cc, c.Cp, c.g);
    std::printf("limits          u in [%g, %g] N, cart velocity in [%g, %g] m/s\n", pb.limits.u_min,
                pb.limits.u_max, pb.limits.xdot_min, pb.limits.xdot_max);
    std::printf("MPC             Ts = %g s, p = %d, c = %d, %zu blocks, tail %s, lambda2 = %g, lambda_u = %g\n",
                pb.mpc.Ts, pb.mpc.p, pb.mpc.c, pb.mpc.blocks.size(), pb.mpc.tail == Tail::Zero ? "zero" : "hold",
                pb.mpc.lambda2, pb.mpc.lambda_u);
    std::printf("                cart-velocity limit on %zu of %d prediction steps; dx_max = %g m\n",
                pb.mpc.velocity_steps.size(), pb.mpc.p, pb.dx_max);
    // Pendulum: the undamped linear model swings at w^2 = g (mC + mp) / (l mC).
    const double w = std::sqrt(c.g * (c.mC + c.mp) / (c.l * c.mC));
    std::printf("pendulum        natural period %.6g s (linear model, undamped)\n", 2 * M_PI / w);
    const Eigen::EigenSolver<Mat4> es(d.Ad);
    std::printf("discrete poles ");
    for (int i = 0; i < 4; ++i) {
        const auto z = es.eigenvalues()(i);
        std::printf(" %.9g%+.9gi", z.real(), z.imag());
    }
    std::printf("\n                (|z| = ");
    for (int i = 0; i < 4; ++i) std::printf("%s%.9g", i ? ", " : "", std::abs(es.eigenvalues()(i)));
    std::printf(")\n");
    (void)qp;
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

int cmd_check(const std::string& file) {
    const LoadedProblem lp = load_problem(file);
    if (lp.kind == ProblemKind::Crane) print_crane_summary(lp.crane, lp.mpqp);
    else std::printf("mpQP file       %s\n", file.c_str());
    print_dimensions(lp.mpqp);
    std::printf("ok\n");
    return 0;
}

int cmd_qp(const std::string& file, const std::string& theta_text) {
    const LoadedProblem lp = load_problem(file);
    const Eigen::VectorXd theta = parse_theta(theta_text, lp.mpqp.theta_box);
    const QPSolution s = solve_reference_qp(lp.mpqp, theta);
    std::printf("theta           ");
    for (Eigen::Index i = 0; i < theta.size(); ++i)
        std::printf("%s%s = %.9g", i ? ", " : "", lp.mpqp.theta_box.names[i].c_str(), theta(i));
    std::printf("\nu0              %.9g\n", s.U(0));
    std::printf("objective       %.9g\n", s.objective);
    std::printf("active set      %zu rows:", s.active.size());
    for (int r : s.active) std::printf(" %s", lp.mpqp.row_names[r].c_str());
    std::printf("\nKKT residual    %.3g (stationarity %.3g, primal %.3g, complementarity %.3g)\n", s.kkt_residual(),
                s.stationarity, s.primal, s.complementarity);
    std::printf("U              ");
    for (Eigen::Index i = 0; i < s.U.size(); ++i) std::printf(" %.9g", s.U(i));
    std::printf("\n");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"empcc: explicit-MPC compiler for overhead cranes (parametric QP -> C99 controller)"};
    app.require_subcommand(1);
    app.footer("Exit codes: 0 ok, 1 usage error, 2 bad input file or value, 3 numerical failure.");

    std::string file, theta;
    auto* check = app.add_subcommand("check", "validate a crane or mpQP file and print a summary");
    check->add_option("FILE", file, "crane parameter file or generic mpQP file (JSON)")->required();
    auto* qp = app.add_subcommand("qp", "solve the QP online at one parameter value (reference solver)");
    qp->add_option("FILE", file, "crane parameter file or generic mpQP file (JSON)")->required();
    qp->add_option("--theta", theta, "parameter, comma-separated (crane: cart velocity, sway angle, sway rate, w1)")
        ->required();

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e) == 0 ? 0 : 1;
    }
    try {
        if (*check) return cmd_check(file);
        if (*qp) return cmd_qp(file, theta);
    } catch (const InputError& e) {
        std::fprintf(stderr, "empcc: error: %s\n", e.what());
        return exit_input;
    } catch (const NumericalError& e) {
        std::fprintf(stderr, "empcc: numerical failure: %s\n", e.what());
        return exit_numerical;
    }
    return 1;
}
