// Checks of a computed partition against the problem it solves.
#pragma once
#include "engine/mpqp.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace empcc {

// N uniform samples of the box, each located in the partition: a feasible sample must lie in a
// region (all facet rows within locate_tol) whose law U = K theta + k is the optimiser to tol.
// Each is first solved by the fast dual active-set QP in double: where its solution passes the
// KKT check the exact reference applies to itself, theta lies in a region of its working set,
// and that region's first-move law agrees with its first move to 1e-3 tol, the sample is decided;
// every other sample (infeasible for the fast QP, a larger residual, another active set's
// region, a difference) is solved by the exact online reference QP (reference_qp, not the
// engine) and judged on the region's whole law, as before.
// Location uses a hash of the fast QP's working set as a first guess, confirmed geometrically,
// and a full scan where the guess fails.
struct SampleCheck {
    std::size_t samples = 0, infeasible = 0, not_located = 0, mismatched = 0, scanned = 0;
    std::size_t exact = 0;         // samples the exact reference QP decided
    std::size_t failed = 0;        // the oracle reached no verdict (counts as a failure)
    double max_error = 0;          // max |U - U_ref|_inf over located samples
    Eigen::VectorXd worst_theta;   // where it occurs (or the first not-located sample)
    bool passed() const { return not_located == 0 && mismatched == 0 && failed == 0; }
};

// Figures of a partition for reports.
struct PartitionSummary {
    std::size_t regions = 0;
    // distinct (K0, k0) on a grid of the partition's tolerances.law_identity relative to the
    // largest entry
    std::size_t first_move_laws = 0;
    std::size_t constant_first_move = 0; // regions where u0 does not depend on theta (K0 = 0)
    std::size_t max_facets = 0;
    double mean_facets = 0;
    double min_radius = 0, median_radius = 0;
};
PartitionSummary summarize(const Partition& partition);

// Certificate of a partition (certificate.cpp), at the tolerances tol (core/tolerances.hpp).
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
    std::size_t facets = 0;            // non-box facets examined
    std::size_t covered = 0;           // covered by regions across
    std::size_t feasibility_boundary = 0;
    std::size_t uncovered = 0;
    std::size_t undecided = 0;         // subtraction stopped by its step cap (counts as a failure)
    std::size_t facet_to_facet_failures = 0;  // covered, but only by several regions together
    std::size_t overlapping_facets = 0;       // same-hyperplane, same-side facet pairs that overlap
    std::size_t thin_overlaps = 0;     // such pairs whose regions' common part has inradius <= tol.thin_overlap
    std::size_t same_optimiser_overlaps = 0;  // such pairs whose optimisers agree there (allowed)
    double same_optimiser_gap = 0;     // the largest relative disagreement among those
    std::size_t multiplicity = 0;      // regions containing the probe point
    struct Hole {
        Eigen::VectorXd point;  // on the facet, where no region lies across
        std::size_t region;     // the facet: row `facet` of this region
        int facet;
    };
    std::vector<Hole> holes;           // one per uncovered facet, ordered by (region, facet)
    std::size_t missing = 0;           // holes where a probe's optimal active set has no stored region
    std::size_t probe_failures = 0;    // holes where the oracle reached no verdict (a failure)
    std::vector<std::vector<std::uint16_t>> missing_active_sets;  // those active sets, for new seeds
    Eigen::VectorXd first_overlap, probe;
    double seconds = 0;
    bool complete() const { return uncovered == 0 && undecided == 0 && overlapping_facets == 0 && multiplicity == 1; }
    bool passed() const { return missing == 0 && probe_failures == 0 && undecided == 0 && overlapping_facets == 0 && multiplicity == 1; }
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
    int repairs = 0;                  // exploration rounds after the first
    std::size_t repaired_regions = 0; // regions those rounds added
};
CertifiedPartition solve_certified(const MpQP& qp, const QpOracle& oracle, const MpqpOptions& options = {}, int max_rounds = 8);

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

SampleCheck sample_check(const MpQP& qp, const QpOracle& oracle, const Partition& partition, std::size_t samples, double tol,
                         std::uint64_t seed = seeds::solve_check, int threads = 2, double locate_tol = Tolerances{}.vertex);

// Absolute tolerance of a law against the exact optimiser: tol.law_match relative to
// max(1, |b|_inf) (the sampled check, the hole probes, a partition file's re-check).
inline double law_match_tolerance(const MpQP& qp, const Tolerances& tol) {
    return tol.law_match * std::max(1.0, qp.b.size() > 0 ? qp.b.cwiseAbs().maxCoeff() : 0.0);
}

// The one definition of a certified partition (solve, generate, a partition file): its
// exploration finished (frontier 0) and its certificate passed. Unresolved facets (facets
// across which no step of the explorer settled a neighbour) do not count against it: the
// certificate examines every facet of every region, those included, and each is covered by
// regions across, lies on the feasibility boundary, or is a hole whose probes find the exact
// optimiser in a stored region; a region missing across an unresolved facet fails it as any other.
bool certified(const Partition& partition, const CoverageCertificate& certificate);
inline bool certified(const CertifiedPartition& cp) { return certified(cp.partition, cp.certificate); }

// A partition read from a file, checked against the problem it claims to solve before it is
// used, for what a solved one is by construction and then for what a solved one must pass
// (the file's checksum finds damage, not edits). By construction, each region lies within the
// critical region of its active set: its first-move law, which goes into the controller as
// stored, is recomputed from the active set (to law_match_tolerance); that law is optimal
// over the region, i.e. the inactive rows hold and the active multipliers are >= 0 at every
// vertex of the region within the box (affine in theta, so at the vertices suffices; by
// LPs where the vertices are not enumerated), to law_match relative to max(1, |b|) and to
// max(1, |lambda|); box facets are box rows (the certificate does not examine them). Since the
// optimiser is unique, this makes every region's law the optimiser wherever the region
// reaches: no region can be enlarged, moved or given another's law, and regions of different
// laws overlap in nothing thicker than those tolerances. Then certified(): the certificate
// shows the regions cover the feasible set (with these regions, a hole probe that lands in a
// region meets a law that is right there, so an explained hole cannot be an enlarged region's
// doing). Last `samples` random points of the box (seeds::recheck: others than solve's check) are
// located and compared with the reference QP (sample_check), an independent cross-check.
// InputError naming `what` and the first region or point that fails.
void recheck_partition(const MpQP& qp, const QpOracle& oracle, const Partition& partition, std::size_t samples,
                       int threads, const std::string& what);

}  // namespace empcc
