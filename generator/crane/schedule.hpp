// The references of a run while hoisting (issue 34): the full online MPC re-formed at the
// measured rope length, and the operator's jog step alpha as a function of the rope length.
// (ZV scheduled on the rope length: crane/zv.hpp; the MPC frozen at the file's length is
// online_mpc_fast of the file's QP, blind to the rope.)
#pragma once
#include "crane/crane_file.hpp"
#include "crane/sim.hpp"

#include <vector>

namespace empcc {

// The full online MPC re-formed every sample at the measured rope length l: build_crane_qp of
// at_rope_length(model, l) in mpQP form, solved as online_mpc_fast solves it (the KKT-checked
// dual QP, the reference QP where the check fails). Nothing is cached, not even for an unchanged
// l: on the paper crane (p = 100, c = 50) a sample costs about 1 ms, against 0.1-0.4 ms for the
// solve alone at a fixed length (building the QP about 0.25 ms, the dual QP's factorisation the
// rest): 1.5 s for a 15 s run. InputError for a rope length that is not finite and positive (a run
// on a constant rope measures none).
RopeController reformed_mpc(const CraneProblem& model);

// alpha(l): the bracketing root of (19) (alpha_by_bracketing) at the rope lengths of a grid,
// interpolated between them.
struct AlphaSchedule {
    std::vector<double> l, alpha;  // the grid, increasing, and alpha at each length [m/s]
    std::vector<double> slope;  // d alpha / dl at each grid length, of the interpolant
    // The grid lengths whose predicted overshoot peaks at the horizon's last step: there the
    // horizon may be too short to see the whole overshoot, and alpha too large (solve_alpha's
    // warning).
    std::vector<double> short_horizon;

    AlphaSchedule() = default;
    // Piecewise cubic Hermite through (l, alpha), Fritsch-Carlson slopes (monotone where the data
    // are); at least two lengths, increasing.
    AlphaSchedule(std::vector<double> l, std::vector<double> alpha);
    double at(double l) const;  // clamped to the grid's ends
};

// The grid: `points` equally spaced lengths from l_min to l_max, each interval then halved until
// the interpolant at its midpoint is within tol of the root solved there (or the interval is a
// millionth of the range). alpha(l) has a kink where the velocity limit stops binding (alpha =
// xdot_max on the shorter ropes): a smooth interpolant through it is off by about the interval
// times the jump in slope / 8, so the grid is refined there, and only there.
struct AlphaGrid {
    double l_min = 0, l_max = 0;  // [m]
    int points = 26;  // >= 2
    double tol = 1e-4;  // [m/s]: on the paper crane an overshoot error of about 5e-5 m
};
AlphaSchedule alpha_schedule(const CraneProblem& model, const AlphaGrid& grid, int threads);

}  // namespace empcc
