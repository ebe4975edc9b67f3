// The per-region LP work of an mpQP enumerator, written once over LpSolver:
// Chebyshev centre, and redundancy removal by one LP per row or by Clarkson's method.
#pragma once
#include "lp.hpp"
#include "regions.hpp"

namespace empcc::bench {

struct Chebyshev {
    bool ok = false;  // the LP was solved to optimality
    bool positive = false;  // radius > 0 (exact for exact solvers, else radius > tol)
    double radius = 0;
    Eigen::VectorXd centre;
};

// max r s.t. a_i x + r <= b_i (unit rows): the largest inscribed ball.
Chebyshev chebyshev(LpSolver& lp, const Region& reg);

struct FacetResult {
    bool ok = true;  // every LP solved to optimality, interior point valid
    std::vector<int> facets;  // non-redundant rows, ascending
    long lps = 0;
    int ties = 0;  // ray shots whose first hit was not unique (Clarkson)
    int screened = 0;  // rows discarded by the bounding-box screen
    int near = 0;  // LP decisions with |optimum - b_j| < 1e-6 (worth an exact re-check)
};

// Classic: for each row j in turn, max a_j x over the rows kept so far with row j relaxed
// to b_j + 1; row j is a facet iff the optimum exceeds b_j, else it is dropped at once
// (so of several identical rows one stays).
FacetResult facets_classic(LpSolver& lp, const Region& reg);

// Clarkson: LPs only over the facets found so far plus the row tested; a row that is not
// redundant yields a point x* outside the polytope, and the ray from the interior point x0
// to x* names a facet (the first row it crosses). Exact solvers shoot the ray exactly.
// With screen, the bounding box of the region (2d LPs over all rows) first discards every
// row that the whole box satisfies with a margin of 1e-9, without an LP.
FacetResult facets_clarkson(LpSolver& lp, const Region& reg, const Eigen::VectorXd& x0, bool screen = false);

}  // namespace empcc::bench
