// Benchmark instances: candidate critical regions of the crane mpQP, built the way an
// enumerator builds them (optimal active set at a point -> affine laws from the KKT
// system -> H-representation in theta of "primal feasible and dual feasible").
#pragma once
#include "core/problem.hpp"

#include <Eigen/Dense>
#include <string>
#include <vector>

namespace empcc::bench {

class LpSolver;

// {theta : A theta <= b}, every row of A of unit Euclidean norm.
struct Region {
    Eigen::VectorXd theta;  // the point the region was built from
    std::vector<int> active;  // optimal active set used for the KKT system (rows of the QP)
    int active_exact = 0;  // size of the exact optimal active set at theta
    int dropped = 0;  // active rows dropped to keep A_W of full row rank
    bool from_walk = false;  // found by crossing a facet of another region
    Eigen::MatrixXd A;
    Eigen::VectorXd b;
    std::vector<std::string> names;  // per row: QP row name, "lambda[row]" or a box face
    std::vector<char> box;  // per row: a face of the parameter box
    int zero_rows = 0;  // rows with vanishing theta part, always satisfied (dropped)
    double law_error = 0;  // |U(theta) - U_ref|_inf of the KKT law at theta
    double violation = 0;  // max(A theta - b): theta should lie in its region
};

struct InstanceOptions {
    int regions = 200;  // regions wanted
    int samples = 0;  // uniform theta drawn (0: 20000 / c)
    int walk = 1000;  // further regions found by crossing facets (0: none)
    double step = 1e-9;  // how far beyond a facet's centre the QP is solved
    unsigned seed = 1;
};

struct InstanceStats {
    int samples = 0;  // theta drawn
    int infeasible = 0;  // samples where the QP has no feasible point
    int distinct = 0;  // distinct optimal active sets among them
    int walked = 0;  // further distinct active sets found across facets
    int regions = 0;  // regions built (chosen at random among all found)
    int licq_failures = 0;  // regions whose exact active set had to be reduced
    int max_active = 0;
    double max_law_error = 0;
    double max_violation = 0;
};

// Uniform samples of the parameter box (fixed seed) give the distinct optimal active sets
// they hit; crossing the facets of those regions (facets found with `lp`, the QP solved
// `step` beyond each facet's centre) adds their neighbours, many of them thin slivers that
// uniform sampling rarely hits. Of the active sets found, `regions` are taken at random
// (alternately sampled and walked ones), each once, as an enumerator meets them.
std::vector<Region> sample_regions(const MpQP& qp, const InstanceOptions& opt, LpSolver* lp, InstanceStats& stats);

}  // namespace empcc::bench
