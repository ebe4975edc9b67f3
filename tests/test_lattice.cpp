// The lattice (max-min) form of the first-move law (lookup/lattice.hpp, issue 35 prototype) on
// the double integrator's partition: it gives every region's law at the region's centre, at
// its facet centres and at random points, and the check catches a broken index set.
#include "engine/mpqp.hpp"
#include "lookup/lattice.hpp"
#include "lookup/merge.hpp"
#include "reference/reference_qp.hpp"
#include "support/problems.hpp"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace empcc;

TEST_CASE("lattice: the double integrator's first move at every region's centre; a broken index set is caught") {
    const MpQP qp = load_mpqp(test::example("double_integrator_mpqp.json"));
    const Partition part = solve_mpqp(qp, reference_oracle());
    const FirstMovePartition merged = merge_regions(first_move_partition(part, qp));
    double scale = 1;
    for (const FirstMoveLaw& l : merged.laws) scale = std::max({scale, std::abs(l.k0), l.K0.cwiseAbs().maxCoeff()});
    const double tol = 1e-7 * scale;

    LatticeStats st;
    const LatticePWA lat = build_lattice(merged, {}, &st);
    REQUIRE(!lat.terms.empty());
    CHECK(st.uncertified == 0);  // every term LP-certified below the first move on every region
    CHECK(st.terms <= st.full_terms);
    CHECK(st.entries <= st.full_entries);
    CHECK(lat.laws_used() == merged.laws.size());

    // every law region's centre, one by one
    for (const LawRegion& r : merged.regions) {
        if (r.law == merged.no_law()) continue;
        CHECK(std::abs(lat.eval(merged.laws, r.center) - merged.laws[static_cast<std::size_t>(r.law)].at(r.center)) <=
              tol);
    }
    const LatticeCheck ok = check_lattice(lat, merged, tol, 5000);
    CHECK(ok.points > merged.regions.size());
    CHECK(ok.failures == 0);

    // the unreduced lattice (a term per region with its full above set; identical terms once)
    // is exact too, and no smaller
    LatticeOptions full;
    full.reduce_literals = full.reduce_terms = false;
    const LatticePWA whole = build_lattice(merged, full);
    CHECK(whole.terms.size() <= st.full_terms);
    CHECK(whole.entries() >= lat.entries());
    CHECK(check_lattice(whole, merged, tol, 5000).failures == 0);

    // A term without its own law: the others lie above that law on the term's regions, so
    // there the term, and the max, exceed the first move (at the region's centre at least).
    const auto longest = std::max_element(lat.terms.begin(), lat.terms.end(),
                                          [](const auto& a, const auto& b) { return a.size() < b.size(); });
    REQUIRE(longest->size() >= 2);
    LatticePWA broken = lat;
    std::vector<int>& t = broken.terms[static_cast<std::size_t>(longest - lat.terms.begin())];
    t.erase(t.begin());
    const LatticeCheck bad = check_lattice(broken, merged, tol, 5000);
    CHECK(bad.failures > 0);
    CHECK(bad.max_error > tol);
}
