// Internal: the small LPs of the mpQP engine, in few variables (theta and a radius).
#pragma once
#include "core/tolerances.hpp"

#include <Eigen/Dense>

#include <vector>

namespace empcc::lp {

enum class Status { Optimal, Infeasible, Unbounded, Failed };

struct Result {
    Status status = Status::Failed;
    double value = 0;  // c'x, within value_tol of the true optimum (exact when solved exactly)
    Eigen::VectorXd x;
};

// Bounds lo <= x <= hi (entries may be infinite). Every engine LP lives in a box around the
// parameter box (plus a radius in [-1, 1]); finite bounds are what make an inexact dual solution a rigorous
// upper bound, so an LP with an infinite bound is validated only if its dual residual
// vanishes there.
struct Bounds {
    Eigen::VectorXd lo, hi;
};

// Accuracy of an accepted floating-point answer, relative to 1 + |value|.
constexpr double value_tol = Tolerances::lp_accuracy;

// max c'x  s.t.  G_i x <= w_i for i in rows, lo <= x <= hi. One call, no state: safe across
// threads. GLPK's dual simplex (presolver off; bench/bench_lp.cpp measured it as the fast
// choice) whose answer is then checked: its primal point must be feasible and the duality gap
// of its (clamped) dual, with the dual residual bounded over the box, below value_tol. GLPK
// does report wrong optima as optimal on ill-conditioned regions (by 1e-3 on near-parallel
// rows); those, and every status other than optimal, go through verify_vertex and then, if
// its check fails, the exact solver.
Result maximize(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                const Eigen::VectorXd& c, const Bounds& bounds);

// As maximize, but GLPK's verdict that the rows are infeasible is taken without the exact
// solver: for callers who lose nothing when a set that GLPK's 1e-10 feasibility tolerance
// cannot meet is called empty.
Result maximize_or_empty(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                         const Eigen::VectorXd& c, const Bounds& bounds);

// A rigorous upper bound on the same LP's value, never an exact solve: weak duality with the
// dense or GLPK dual (loose where those are poor), or the bounds alone. For screens that
// need an outer bound, not the optimum (bounding boxes).
double upper_bound(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                   const Eigen::VectorXd& c, const Bounds& bounds);

// GLPK's maximiser of the same LP, unchecked (false if GLPK does not report optimal): a
// candidate point that the caller must verify itself.
bool maximizer_guess(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                     const Eigen::VectorXd& c, const Bounds& bounds, Eigen::VectorXd& x);

// The same LP decided where its value is within close of threshold: GLPK's answer, checked
// as in maximize; near the threshold (or if GLPK fails) GLPK's optimal basis verified in 50
// digits (verify_vertex), and only where that fails the exact solver.
Result maximize_near(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                     const Eigen::VectorXd& c, const Bounds& bounds, double threshold, double close);

// GLPK's final basis: the nonbasic constraints, which hold with equality at its vertex.
struct Basis {
    std::vector<int> rows;  // positions in `rows` of the LP at their bound w
    std::vector<int> at_lower;  // variables at their lower bound
    std::vector<int> at_upper;  // variables at their upper bound
};

// The LP by a dual simplex on d x d bases (lp_dense.cpp), unchecked: its vertex x, the row
// duals y >= 0 and the basis; false where it gives up (an infinite bound, d > 16, cycling, a
// near-singular basis, or rows it finds infeasible). The first try of maximize and
// maximize_near, whose answers are then validated as GLPK's are.
bool dense_optimum(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                   const Eigen::VectorXd& c, const Bounds& bounds, Eigen::VectorXd& x, Eigen::VectorXd& y,
                   Basis& basis);

// The vertex of basis, its duals and both feasibilities in 50 digits (lp_vertex.cpp); false
// if the basis is singular or not optimal, res untouched.
bool verify_vertex(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                   const Eigen::VectorXd& c, const Bounds& bounds, const Basis& basis, Result& res);

// The same LP solved exactly (CGAL, Gmpzf) on the double data: for close calls.
Result maximize_exact(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                      const Eigen::VectorXd& c, const Bounds& bounds);

// The bounds with one more variable in [lo, hi] appended (a Chebyshev radius).
Bounds append(const Bounds& b, double lo, double hi);

}  // namespace empcc::lp
