// Internal: the critical region of one active set, from its KKT solution in 50 digits;
// shared by the laws (mpqp.cpp) and the exploration (explorer.cpp).
#pragma once
#include "engine/kkt.hpp"
#include "numerics/polytope.hpp"

namespace empcc {

// The KKT solves are all in 50 digits (kkt_precise.cpp; the region rows accumulated from them
// in double-double): in double, trusted down to Cholesky pivot ratios of 1e-2, facet rows on
// the crane are off by up to ~1e-9, enough for neighbours' twin facets to disagree and for
// the QP across a facet to land on the wrong side of it.
struct KktData {
    const MpQP& qp;
    kkt::PreciseKkt precise;
    lp::Bounds box;  // variable bounds of the region LPs
    explicit KktData(const MpQP& q) : qp(q), precise(q), box(poly::lp_bounds(q.theta_box.lo, q.theta_box.hi)) {}

    // Law of W, and the candidate rows of its region if rows is given; false if W's rows are
    // dependent.
    bool solve(const kkt::ActiveSet& W, AffineLaw& law, kkt::Candidate* rows) const {
        return precise.solve(W, law, rows);
    }
};

// Law, candidate rows, Chebyshev ball and facets of W; false if W gives no full-dimensional
// region (dependent rows, empty, or thinner than min_radius). The law goes to *law if given.
bool region_of(const KktData& kd, const kkt::ActiveSet& W, double min_radius, CriticalRegion& reg,
               AffineLaw* law = nullptr);

}  // namespace empcc
