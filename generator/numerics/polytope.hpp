// Internal: H-polytope geometry on top of the validated LPs (lp.hpp): Chebyshev balls,
// bounding boxes and redundancy removal, for the mpQP engine and the certificate. Rows are
// unit normals; every LP is solved within lp_bounds of the parameter box.
#pragma once
#include "numerics/lp.hpp"

#include <Eigen/Dense>

#include <cstdint>
#include <optional>
#include <vector>

namespace empcc::poly {

// LP answers within close_call of a decision threshold are re-solved exactly: validated
// GLPK answers are accurate to lp::value_tol, while true facet margins down to 7e-8 and
// regions of radius 1e-9 occur in the crane mpQP.
constexpr double close_call = Tolerances::lp_close_call;
constexpr double facet_tol = Tolerances::redundant_row;

std::vector<int> all_rows(Eigen::Index m);

// Variable bounds for the LPs of regions in the box [lo, hi]: the box widened by its own size
// on each side. Not the box itself: its rows are ordinary constraints of a region that must
// be able to come out as facets, and the bounds only make the LPs bounded and validatable.
lp::Bounds lp_bounds(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi);

// Radius of the largest ball in {G x <= w} within the box, its centre in centre; negative
// if the set is empty (-1 also when the LP fails). Exact near *decide_at (default 0); with
// nullopt the validated floating-point answer (within lp::value_tol).
double chebyshev(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& box, Eigen::VectorXd& centre,
                 std::optional<double> decide_at = 0.0);

// Chebyshev radius of {G x <= w} within the hyperplane h x = hw (row norms projected onto
// it), and its centre in *centre if given; below zero (or -1 on failure) if empty. Exact
// where it matters for a comparison with *decide_at (radii near 0 are common: touching
// pieces); without decide_at, the validated floating-point answer (within lp::value_tol).
double centre_in_hyperplane(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const Eigen::RowVectorXd& h, double hw,
                            const lp::Bounds& box, Eigen::VectorXd* centre, std::optional<double> decide_at);

// The same for facet f of {G x <= w}: the relative-interior centre of that facet.
double facet_centre(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, int f, const lp::Bounds& box,
                    Eigen::VectorXd& centre);

// An axis box around a set: a row whose maximum over the box is below its offset misses the
// set, without an LP of its own.
struct BoundingBox {
    bool valid = true;
    Eigen::VectorXd lo, hi;
    double max_of(const Eigen::RowVectorXd& g) const {
        return (g.array().max(0) * hi.transpose().array() + g.array().min(0) * lo.transpose().array()).sum();
    }
};

// Bounding box of {G x <= w} from 2d LPs, widened by close_call; valid = false if an LP fails.
BoundingBox bounding_box(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& bounds);

// A box around {G x <= w} within the bounds, from 2d rigorous upper bounds (lp::upper_bound:
// no exact LP, loose where the LPs are ill-conditioned), widened as bounding_box: the
// facets' screen, where a looser box only costs an LP.
BoundingBox outer_box(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& bounds);

// The rows that are facets of {G x <= w} (x0 strictly inside), ascending.
std::vector<int> facets(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& box,
                        const Eigen::VectorXd& x0);

// G and w without row skip.
void drop_row(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, int skip, Eigen::MatrixXd& Gout,
              Eigen::VectorXd& wout);

// Vertices of the bounded polytope {G x <= w} as columns, deduplicated: the solutions of the
// well-conditioned d-row subsystems that satisfy every row within tol. False (V untouched)
// when there are more than max_subsets subsystems or d > 8: the caller then uses LPs.
bool vertices(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, double tol, std::size_t max_subsets,
              Eigen::MatrixXd& V);

}  // namespace empcc::poly
