// empcc qp FILE --theta ...: the QP solved online at one parameter value (reference solver).
#include "cli/commands.hpp"
#include "cli/report.hpp"
#include "reference/reference_qp.hpp"

#include <memory>

namespace empcc::cli {

namespace {

struct QpArgs {
    std::string file, theta;
};

int cmd_qp(const QpArgs& a) {
    const LoadedProblem lp = load_problem(a.file);
    const Eigen::VectorXd theta = parse_theta(a.theta, lp.mpqp.theta_box);
    const QPSolution s = solve_reference_qp(lp.mpqp, theta);
    print_qp_solution(lp.mpqp, theta, s);
    return 0;
}

}  // namespace

Command add_qp(CLI::App& app) {
    auto a = std::make_shared<QpArgs>();
    auto* qp = app.add_subcommand("qp", "solve the QP online at one parameter value (reference solver)");
    add_problem_file(qp, a->file);
    qp->add_option("--theta", a->theta, "parameter, comma-separated (crane: cart velocity, sway angle, sway rate, w1)")
        ->required();
    return {qp, [a] { return cmd_qp(*a); }};
}

}  // namespace empcc::cli
