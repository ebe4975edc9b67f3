// Partition files are untrusted: `generate --partition` and `verify --partition` must accept
// only what a solved partition passes (each region within its active set's critical region,
// coverage by the certificate), whatever the file says. Each tampered file is written with
// write_partition, so its checksum is recomputed (FNV-1a finds damage, not edits): only the
// re-check where a partition is used can refuse it.
#include "core/error.hpp"
#include "crane/qp.hpp"
#include "engine/sampled_check.hpp"
#include "engine/partition_io.hpp"
#include "pipeline/pipeline.hpp"
#include "reference/reference_qp.hpp"
#include "support/problems.hpp"
#include "support/scratch.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

#include <algorithm>
#include <cmath>
#include <string>

using namespace empcc;
using Catch::Contains;

namespace {

// The partition as partition_of takes it from a file (name: of the file written in the
// temporary directory).
Partition read_back(const LoadedProblem& problem, const Partition& part, const std::string& name) {
    const std::string path = (empcc_test::scratch_dir() / name).string();
    write_partition(path, problem.mpqp, part);
    PartitionOptions o;
    o.file = path;
    return partition_of(problem, o);
}

// The old re-check's blind spot: the 2000 samples, each located first in a region of its own
// active set, all pass on the tampered partition (so only the new checks refuse it).
bool samples_pass(const LoadedProblem& problem, const Partition& part) {
    const double tol = law_match_tolerance(problem.mpqp, part.tolerances);
    return sample_check(problem.mpqp, reference_oracle(), part, 2000, tol, seeds::recheck).passed();
}

// Index of the region of the largest Chebyshev radius.
std::size_t roundest(const Partition& p) {
    std::size_t big = 0;
    for (std::size_t i = 1; i < p.regions.size(); ++i)
        if (p.regions[i].radius > p.regions[big].radius) big = i;
    return big;
}

}  // namespace

TEST_CASE("double integrator: a region enlarged to the whole box is refused, naming file and region", "[untrusted]") {
    const LoadedProblem di = load_problem(test::example("double_integrator_mpqp.json"));
    const Partition part = solve_certified(di.mpqp, reference_oracle()).partition;
    REQUIRE(part.regions.size() == 9);
    CHECK(read_back(di, part, "untrusted_di.json").regions.size() == 9);  // the solved one passes

    // Region 6's facets replaced by the one row theta0 <= 1000: it covers the box (its law is
    // then wrong on most of it: max |du0| = 2 against 1e-6).
    Partition t = part;
    CriticalRegion& r = t.regions[6];
    r.G = Eigen::RowVector2d(1, 0);
    r.w = Eigen::VectorXd::Constant(1, 1000);
    r.source = {{FacetSource::Primal, 0}};
    CHECK(samples_pass(di, t));
    for (const char* path : {"untrusted_di_r6.json", "untrusted_di_r6.bin"})
        CHECK_THROWS_WITH(read_back(di, t, path),
                          Contains("--partition " + (empcc_test::scratch_dir() / path).string()) &&
                              Contains("region 6: it reaches beyond its active set's critical region"));
}

TEST_CASE("binary partition: a region with no facets, or one of the box's sides only, is refused", "[untrusted]") {
    const LoadedProblem di = load_problem(test::example("double_integrator_mpqp.json"));
    const Partition part = solve_certified(di.mpqp, reference_oracle()).partition;
    const std::size_t i = roundest(part);
    const std::string at = "region " + std::to_string(i) + ": ";
    {
        Partition t = part;
        t.regions[i].G.resize(0, 2);
        t.regions[i].w.resize(0);
        t.regions[i].source.clear();
        CHECK(samples_pass(di, t));
        CHECK_THROWS_WITH(read_back(di, t, "untrusted_nofacet.bin"),
                          Contains("untrusted_nofacet.bin") && Contains(at + "it reaches beyond"));
    }
    {
        Partition t = part;  // the box's four sides, each named as such (the certificate skips box facets)
        CriticalRegion& r = t.regions[i];
        r.G = Eigen::MatrixXd(4, 2);
        r.G << -1, 0, 1, 0, 0, -1, 0, 1;
        r.w = Eigen::Vector4d(5, 5, 5, 5);
        r.source = {{FacetSource::Box, 0}, {FacetSource::Box, 1}, {FacetSource::Box, 2}, {FacetSource::Box, 3}};
        CHECK(samples_pass(di, t));
        CHECK_THROWS_WITH(read_back(di, t, "untrusted_box.bin"),
                          Contains("untrusted_box.bin") && Contains(at + "it reaches beyond"));
        // A facet inside the box that calls itself a side of the box: the certificate would not look at it.
        Partition u = part;
        for (std::size_t f = 0; f < u.regions[i].source.size(); ++f)
            if (u.regions[i].source[f].kind != FacetSource::Box) {
                u.regions[i].source[f] = {FacetSource::Box, 1};
                break;
            }
        CHECK_THROWS_WITH(read_back(di, u, "untrusted_side.bin"),
                          Contains(at + "facet") && Contains("called a side of the box"));
        // A facet row and offset scaled by 1e200 (the reader refuses magnitudes beyond 1e150) or by
        // 2: the same half-space, but not a unit row, which every tolerance in theta units assumes
        // (and which would reach the LPs otherwise).
        Partition v = part;
        v.regions[i].G.row(0) *= 1e200;
        v.regions[i].w(0) *= 1e200;
        CHECK_THROWS_WITH(read_back(di, v, "untrusted_scaled.bin"), Contains("beyond 1e+150 in magnitude"));
        v = part;
        v.regions[i].G.row(0) *= 2;
        v.regions[i].w(0) *= 2;
        CHECK_THROWS_WITH(read_back(di, v, "untrusted_doubled.bin"),
                          Contains(at + "facet 0: its normal is not of unit length"));
    }
}

TEST_CASE("crane c = 3: a facet moved out, or a copy with another region's law inserted first, is refused",
          "[untrusted]") {
    const CraneProblem pb = test::paper_crane(3);
    const LoadedProblem c3 = crane_problem("c3.json", pb);
    const Partition part = solve_certified(c3.mpqp, reference_oracle()).partition;
    CHECK(read_back(c3, part, "untrusted_c3.bin").regions.size() == part.regions.size());

    const std::size_t big = roundest(part);
    {  // one facet of the roundest region 0.5 further out (theta units: the box is +-1 .. +-1.05)
        Partition t = part;
        CriticalRegion& r = t.regions[big];
        std::size_t f = 0;
        while (r.source[f].kind == FacetSource::Box) ++f;
        r.w(static_cast<Eigen::Index>(f)) += 0.5;
        // (the 2000 samples of the old re-check pass here too: measured, left out for time)
        CHECK_THROWS_WITH(read_back(c3, t, "untrusted_c3_offset.bin"),
                          Contains("region " + std::to_string(big) + ": it reaches beyond"));
    }
    {  // the roundest region's copy, carrying another region's active set and (matching) law, first
        std::size_t other = 0;
        while (other == big || std::abs(part.regions[other].k0 - part.regions[big].k0) < 1) ++other;
        Partition t = part;
        CriticalRegion copy = part.regions[big];
        copy.active = part.regions[other].active;
        copy.K0 = part.regions[other].K0;
        copy.k0 = part.regions[other].k0;
        for (FacetSource& src : copy.source)  // sources in range for the other active set
            if (src.kind != FacetSource::Box) src = {FacetSource::Primal, 0};
        t.regions.insert(t.regions.begin(), copy);
        // (the 2000 samples of the old re-check pass here too: measured, left out for time)
        CHECK_THROWS_WITH(read_back(c3, t, "untrusted_c3_copy.bin"),
                          Contains("untrusted_c3_copy.bin") && Contains("region 0: it reaches beyond"));
    }
    {  // a region removed: the certificate finds it missing
        Partition t = part;
        t.regions.erase(t.regions.begin() + static_cast<std::ptrdiff_t>(big));
        CHECK_THROWS_WITH(read_back(c3, t, "untrusted_c3_removed.bin"),
                          Contains("not certified") && Contains("region missing"));
    }
}

TEST_CASE("one definition of a certified partition: finished and the certificate passed, unresolved facets included",
          "[untrusted]") {
    const LoadedProblem di = load_problem(test::example("double_integrator_mpqp.json"));
    CertifiedPartition cp = solve_certified(di.mpqp, reference_oracle());
    REQUIRE(certified(cp));
    // An unresolved facet is examined by the certificate as every other facet: it is covered,
    // so it does not make the partition uncertified.
    const CriticalRegion& r = cp.partition.regions[0];
    cp.partition.unresolved.push_back({r.active, r.center, r.G.row(0).transpose()});
    CHECK(certified(cp));
    CertifiedPartition stopped = cp;
    stopped.partition.frontier = 1;
    CHECK_FALSE(certified(stopped));
    CertifiedPartition hole = cp;
    hole.certificate.missing = 1;
    CHECK_FALSE(certified(hole));
}

TEST_CASE("degeneracy is accepted: LICQ failure, and one region described twice by two bases of its active set",
          "[untrusted]") {
    const MpQP qp = test::degenerate_mpqp();
    const Partition p = solve_certified(qp, reference_oracle()).partition;
    CHECK_NOTHROW(recheck_partition(qp, reference_oracle(), p, 2000, 2, "degenerate"));
    const Partition twice = test::corner_described_twice(p);
    REQUIRE(twice.regions.size() == p.regions.size() + 1);
    REQUIRE(std::none_of(p.regions.begin(), p.regions.end(),
                         [&](const CriticalRegion& r) { return r.active == twice.regions.back().active; }));
    CHECK_NOTHROW(recheck_partition(qp, reference_oracle(), twice, 2000, 2, "degenerate twice"));
}
