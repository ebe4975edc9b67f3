// Velocity step amplitude alpha from the allowed stopping overshoot (paper section IV).
//
// Problem (19): maximise alpha s.t. F0 x0 + G0 U0 <= dx_max, x0 = (0, alpha, 0, 0), U0 the
// minimiser of (12) at that state with the button released (w1 = 0). In the mpQP's
// parameter this is theta = (alpha, 0, 0, 0). The cart position of x0 is zero, so the
// predicted payload position DeltaX of (18) is the travel after release.
//
// Two independent solvers: Ipopt on the single-level NLP (the inner QP replaced by its KKT
// conditions) and a bracketing root search on f(alpha) = max DeltaX(alpha) - dx_max with
// the exact reference QP. U0(alpha) is piecewise affine (mpQP), so f is continuous and
// piecewise affine, and the secant steps land on the root once they share its piece.
#pragma once
#include "crane/crane_file.hpp"
#include "crane/qp.hpp"
#include "reference/reference_qp.hpp"
#include "crane/sim.hpp"

#include <string>
#include <vector>

namespace empcc {

// The data of (19) for one QP (12).
struct ReleaseProblem {
    MpQP qp;  // (12) in mpQP form, theta = (cart velocity, sway angle, sway rate, w1)
    Eigen::MatrixXd F0;  // (18): p x 4, payload position y0(k+1..k+p) from x(k)
    Eigen::MatrixXd G0;  // (18): p x n
    double xdot_max = 0;  // alpha ranges over (0, xdot_max]
};

ReleaseProblem release_problem(const CraneQP& qp, const CraneProblem& problem);
ReleaseProblem release_problem(const CraneProblem& problem);  // with the file's ZOH model

// theta = (alpha, 0, 0, 0): steady state at cart velocity alpha, no sway, button released.
Eigen::VectorXd release_theta(double alpha);

// (18) with U0 from the reference QP.
struct Overshoot {
    double alpha = 0;
    Eigen::VectorXd DeltaX;  // predicted travel after release, steps 1..p
    double max = 0;  // max(DeltaX)
    int peak_step = 0;  // 1-based step of the max (= p: the horizon may be too short)
    QPSolution U0;
};
Overshoot predicted_overshoot(const ReleaseProblem& rp, double alpha);

// Bracketing cross-check: secant on f with a bisection safeguard.
struct RootSearch {
    double alpha = 0;
    double f = 0;  // max DeltaX(alpha) - dx_max at the returned alpha
    int evaluations = 0;  // values of f used (one reference QP solve each)
};

// Ipopt on the single-level reformulation of (19).
struct IpoptResult {
    double alpha = 0;
    std::string status;  // Ipopt's return status of the last relaxation
    int iterations = 0;  // summed over the relaxations
    double eps = 0;  // final relaxation lambda_i s_i <= eps (scaled units)
    double complementarity = 0;  // final max_i lambda_i s_i (scaled units)
    double overshoot = 0;  // max(F0 x0 + G0 U) at Ipopt's U
};

struct AlphaResult {
    double dx_max = 0;
    double alpha = 0;  // the answer: the bracketing root (see solve_alpha)
    bool limit_active = false;  // false: even alpha = xdot_max overshoots no more than dx_max
    double reachable = 0;  // overshoot at alpha = xdot_max: the limit is active for dx_max below it
    Overshoot at_alpha;
    std::vector<std::string> active_rows;  // QP (12) rows active at the release state
    RootSearch bracketing;
    IpoptResult ipopt;
    // "" or why alpha may be wrong: the predicted overshoot peaks at the horizon's last step, so
    // a longer horizon could see it grow (alpha too large). Printed by alpha, generate and
    // simulate and written into the controller's header.
    std::string warning;
};

// Solves (19) both ways and fails (NumericalError) unless they agree to 1e-6 m/s. The
// bracketing root is returned as alpha: its overshoot meets dx_max to 1e-12 m, Ipopt's only
// up to its relaxation. InputError if dx_max <= 0 (the reachable range is named).
AlphaResult solve_alpha(const ReleaseProblem& rp, double dx_max);

RootSearch alpha_by_bracketing(const ReleaseProblem& rp, double dx_max);
IpoptResult alpha_by_ipopt(const ReleaseProblem& rp, double dx_max);

// The monotone map dx_max -> alpha on `points` equally spaced dx_max from dx_lo up to the
// overshoot reachable at xdot_max (where alpha = xdot_max). For the generated controller:
// the drive interpolates it, so the operator can change dx_max at run time.
struct AlphaTableEntry {
    double dx_max = 0;
    double alpha = 0;
};
std::vector<AlphaTableEntry> alpha_table(const ReleaseProblem& rp, int points = 30, double dx_lo = 0.05);

// How the modelling choices of section II-III move alpha at the given dx_max.
struct ModellingChoice {
    std::string name;
    double alpha = 0;
};
// Baseline (the file: ZOH, its tail, 1/2 of (12), A(2,4) = Cp/(l mC), its g), then one
// change at a time: Euler, the other tail, cost of (19) without the 1/2, A(2,4) = Cp/mC as
// printed, g = 9.80665 (or 9.81 if the file has 9.80665).
std::vector<ModellingChoice> modelling_choice_study(const CraneProblem& problem, double dx_max);

// Closed-loop check of (19): the paper's jog (section V) at jog.alpha under the online MPC on
// the linear model and on the nonlinear crane (1), both with the file's parameters. The
// two runs go on two threads (each solves one QP per sampling period).
struct ClosedLoopCheck {
    double predicted = 0;  // max DeltaX of (18) at jog.alpha, the open-loop prediction
    ReleaseOvershoot linear, nonlinear;
};
ClosedLoopCheck closed_loop_check(const CraneProblem& problem, const ReleaseProblem& rp, const JogScenario& jog);

}  // namespace empcc
