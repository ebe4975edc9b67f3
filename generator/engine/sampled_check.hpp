// The sampled check of a partition against the exact QP, and the re-check of a partition
// read from a file (sampled_check.cpp); the coverage certificate is coverage_certificate.hpp.
#pragma once
#include "engine/coverage_certificate.hpp"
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
// engine) and judged on the region's whole law.
// Location uses a hash of the fast QP's working set as a first guess, confirmed geometrically,
// and a full scan where the guess fails.
struct SampleCheck {
    std::size_t samples = 0, infeasible = 0, not_located = 0, mismatched = 0, scanned = 0;
    std::size_t exact = 0;  // samples the exact reference QP decided
    std::size_t failed = 0;  // the oracle reached no verdict (counts as a failure)
    double max_error = 0;  // max |U - U_ref|_inf over located samples
    Eigen::VectorXd worst_theta;  // where it occurs (or the first not-located sample)
    bool passed() const { return not_located == 0 && mismatched == 0 && failed == 0; }
};

// Figures of a partition for reports.
struct PartitionSummary {
    std::size_t regions = 0;
    // distinct (K0, k0) on a grid of the partition's tolerances.law_identity relative to the
    // largest entry
    std::size_t first_move_laws = 0;
    std::size_t constant_first_move = 0;  // regions where u0 does not depend on theta (K0 = 0)
    std::size_t max_facets = 0;
    double mean_facets = 0;
    double min_radius = 0, median_radius = 0;
};
PartitionSummary summarize(const Partition& partition);
SampleCheck sample_check(const MpQP& qp, const QpOracle& oracle, const Partition& partition, std::size_t samples,
                         double tol, std::uint64_t seed = seeds::solve_check, int threads = 2,
                         double locate_tol = Tolerances{}.vertex);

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
