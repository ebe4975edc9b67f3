// The coverage certificate of a partition (coverage_certificate.cpp): every facet covered by
// regions across it or on the feasible set's boundary, no conflicting overlap.
#pragma once
#include "engine/mpqp.hpp"

#include <algorithm>
#include <cstddef>
#include <vector>

namespace empcc {

// Absolute tolerance of a law against the exact optimiser: tol.law_match relative to
// max(1, |b|_inf) (the sampled check, the hole probes, a partition file's re-check).
inline double law_match_tolerance(const MpQP& qp, const Tolerances& tol) {
    return tol.law_match * std::max(1.0, qp.b.size() > 0 ? qp.b.cwiseAbs().maxCoeff() : 0.0);
}

// Certificate of a partition, at the tolerances tol (core/tolerances.hpp).
// Completeness: every facet of every region is covered by the facets of regions across it
// (facets paired within tol.same_plane), or lies on the boundary of the box or of the
// feasible set (an exact LP over (U, theta) shows nothing feasible lies beyond it); pieces of
// in-facet inradius below tol.cover (+- Tolerances::lp_accuracy, the accuracy of the
// validated floating-point LPs that measure them) are not resolved (the stated size of a
// hole it can miss), and vertices are compared to tol.vertex. No conflicting overlap: facets
// on one hyperplane and one side do not overlap within it (beyond tol.cover, and with the
// regions' common part thicker than an inradius of tol.thin_overlap) unless the two regions'
// optimisers agree over their common part (to tol.same_optimiser relative to 1 + |U|, by LP:
// under LICQ failure several bases of one degenerate active set describe the same law), and
// exactly one region contains a probe point; with coverage this makes every point of the
// feasible set lie in one region or in several with the same optimiser (the count can only
// change at a facet crossing).
// Holes (uncovered pieces) are then probed by the exact reference QP just across their
// centre (1e-8 and 1e-10): a hole is explained when each probe is infeasible or lies in the
// stored region of its exact optimal active set with a law matching the optimiser to
// tol.law_match, and missing otherwise (a region is absent).
// complete() is the full proof; passed() accepts explained holes (pieces where the facet
// geometry of slivers, radius ~1e-9, defeats the matching but the QP finds nothing new).
struct CoverageCertificate {
    std::size_t facets = 0;  // non-box facets examined
    std::size_t covered = 0;  // covered by regions across
    std::size_t feasibility_boundary = 0;
    std::size_t uncovered = 0;
    std::size_t undecided = 0;  // subtraction stopped by its step cap (counts as a failure)
    std::size_t facet_to_facet_failures = 0;  // covered, but only by several regions together
    std::size_t overlapping_facets = 0;  // same-hyperplane, same-side facet pairs that overlap
    std::size_t thin_overlaps = 0;  // such pairs whose regions' common part has inradius <= tol.thin_overlap
    std::size_t same_optimiser_overlaps = 0;  // such pairs whose optimisers agree there (allowed)
    double same_optimiser_gap = 0;  // the largest relative disagreement among those
    std::size_t multiplicity = 0;  // regions containing the probe point
    struct Hole {
        Eigen::VectorXd point;  // on the facet, where no region lies across
        std::size_t region;  // the facet: row `facet` of this region
        int facet;
    };
    std::vector<Hole> holes;  // one per uncovered facet, ordered by (region, facet)
    std::size_t missing = 0;  // holes where a probe's optimal active set has no stored region
    std::size_t probe_failures = 0;  // holes where the oracle reached no verdict (a failure)
    std::vector<std::vector<std::uint16_t>> missing_active_sets;  // those active sets, for new seeds
    Eigen::VectorXd first_overlap, probe;
    double seconds = 0;
    bool complete() const { return uncovered == 0 && undecided == 0 && overlapping_facets == 0 && multiplicity == 1; }
    bool passed() const {
        return missing == 0 && probe_failures == 0 && undecided == 0 && overlapping_facets == 0 && multiplicity == 1;
    }
};

CoverageCertificate coverage_certificate(const MpQP& qp, const QpOracle& oracle, const Partition& partition,
                                         const Tolerances& tol = {}, int threads = 2);

// The partition with its certificate: explore, certify, and continue the exploration from
// the active sets the certificate found missing, until none is (at most max_rounds repairs);
// both at options.tol.
// Adjacency exploration misses regions behind facets that several regions share (no
// facet-to-facet property); the certificate is what finds them. An exploration stopped by
// options.time_limit is returned uncertified (certificate.passed() is false).
struct CertifiedPartition {
    Partition partition;
    CoverageCertificate certificate;
    int repairs = 0;  // exploration rounds after the first
    std::size_t repaired_regions = 0;  // regions those rounds added
};
CertifiedPartition solve_certified(const MpQP& qp, const QpOracle& oracle, const MpqpOptions& options = {},
                                   int max_rounds = 8);

// The feasible parameter set K = {theta in box : A U <= b + S theta for some U} as
// G theta <= w (unit rows, one per hyperplane, box rows left out): the non-box facets of the
// regions that no region lies across, each confirmed on K's boundary by the exact LP of the
// certificate (a hole's facet is not), at partition.tolerances. Empty when the whole box is
// feasible. The exact LPs on `threads` threads.
struct Halfspaces {
    Eigen::MatrixXd G;
    Eigen::VectorXd w;
};
Halfspaces feasible_set_facets(const MpQP& qp, const Partition& partition, int threads = 2);

// The one definition of a certified partition (solve, generate, a partition file): its
// exploration finished (frontier 0) and its certificate passed. Unresolved facets (facets
// across which no step of the explorer settled a neighbour) do not count against it: the
// certificate examines every facet of every region, those included, and each is covered by
// regions across, lies on the feasibility boundary, or is a hole whose probes find the exact
// optimiser in a stored region; a region missing across an unresolved facet fails it as any other.
bool certified(const Partition& partition, const CoverageCertificate& certificate);
inline bool certified(const CertifiedPartition& cp) { return certified(cp.partition, cp.certificate); }

}  // namespace empcc
