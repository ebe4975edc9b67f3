// The tolerance policy: one list of values, stored with partitions and honoured on reading;
// a partition file re-checked against its problem where it is used.
#include "core/error.hpp"
#include "core/tolerances.hpp"
#include "engine/sampled_check.hpp"
#include "engine/partition_io.hpp"
#include "pipeline/pipeline.hpp"
#include "reference/reference_qp.hpp"
#include "support/scratch.hpp"

#include <catch2/catch.hpp>

#include <filesystem>

#include <cstdio>
#include <fstream>
#include <algorithm>
#include <set>
#include <sstream>

using namespace empcc;

TEST_CASE("tolerance entries name every value once and the choices read back", "[tolerances]") {
    const Tolerances tol;
    const auto entries = tolerance_entries(tol);
    std::set<std::string> names;
    for (const auto& [name, value] : entries) {
        CHECK(names.insert(name).second);
        CHECK(value > 0);
    }
    // Every choice can be set by name and is then what the entries report; the fixed
    // accuracies cannot be set.
    Tolerances changed;
    std::size_t choices = 0;
    for (const auto& [name, value] : entries) {
        Tolerances scratch;
        if (set_tolerance(scratch, name, 2 * value)) {
            ++choices;
            set_tolerance(changed, name, 2 * value);
        }
    }
    CHECK(choices == entries.size() - 11);  // the fixed accuracies are not choices
    const auto after = tolerance_entries(changed);
    std::size_t doubled = 0;
    for (std::size_t i = 0; i < entries.size(); ++i) doubled += after[i].second == 2 * entries[i].second;
    CHECK(doubled == choices);
    CHECK_FALSE(set_tolerance(changed, "no_such_tolerance", 1));
    CHECK_FALSE(same_engine_tolerances(tol, changed));
    Tolerances lookup_only = tol;
    lookup_only.merge *= 2;  // a lookup choice: the partition does not depend on it
    CHECK(same_engine_tolerances(tol, lookup_only));
    // describe() prints each entry in its shortest exact form.
    const std::string text = describe(tol, "# ");
    CHECK(text.find("# min_radius = 1e-12\n") != std::string::npos);
    CHECK(text.find("# vertex = 1e-09\n") != std::string::npos);
    CHECK(std::count(text.begin(), text.end(), '\n') + 1 == static_cast<long>(entries.size()));
}

TEST_CASE("partition files store the policy and the pipeline refuses another", "[tolerances]") {
    const LoadedProblem lp = load_problem(EMPCC_SOURCE_DIR "/examples/double_integrator_mpqp.json");
    MpqpOptions mo;
    mo.tol.min_radius = 2e-12;
    const Partition part = solve_mpqp(lp.mpqp, reference_oracle(), mo);
    CHECK(part.tolerances.min_radius == 2e-12);
    for (const char* ext : {".json", ".bin"}) {
        const std::string path =
            (empcc_test::scratch_dir() / (std::string("test_tolerances_partition") + ext)).string();
        write_partition(path, lp.mpqp, part);
        const PartitionFile pf = read_partition(path);
        CHECK(pf.partition.tolerances.min_radius == 2e-12);
        CHECK(same_engine_tolerances(pf.partition.tolerances, part.tolerances));
        PartitionOptions po;
        po.file = path;
        CHECK_THROWS_AS(partition_of(lp, po), InputError);  // the default policy has 1e-12
        po.tol.min_radius = 2e-12;
        CHECK(partition_of(lp, po).regions.size() == part.regions.size());
        std::remove(path.c_str());
    }
}

TEST_CASE("a partition file is re-checked against its problem where it is used", "[tolerances]") {
    const LoadedProblem lp = load_problem(EMPCC_SOURCE_DIR "/examples/double_integrator_mpqp.json");
    const Partition part = solve_certified(lp.mpqp, reference_oracle()).partition;
    REQUIRE(part.regions.size() >= 3);
    PartitionOptions po;
    po.file = (empcc_test::scratch_dir() / "empcc_test_recheck.bin").string();
    // Each edit is written by write_partition, so the checksum holds and only the re-check
    // can find it.
    const auto used = [&](const Partition& p) {
        write_partition(po.file, lp.mpqp, p);
        return partition_of(lp, po).regions.size();
    };
    CHECK(used(part) == part.regions.size());
    Partition shifted = part;
    shifted.regions[1].k0 += 100;  // 100 N more in one region
    CHECK_THROWS_WITH(used(shifted),
                      Catch::Contains("region 1: its first-move law differs from its active set's by 100"));
    Partition tilted = part;
    tilted.regions.back().K0(0) *= 1.001;
    CHECK_THROWS_WITH(used(tilted), Catch::Contains("its first-move law differs"));
    // One region left: the rest of the box lies in none.
    Partition one = part;
    one.regions.resize(1);
    CHECK_THROWS_WITH(used(one), Catch::Contains("not certified: it does not cover the feasible set"));
    // Laws consistent with their active sets but in each other's polytopes.
    Partition swapped = part;
    std::size_t a = 0, b = 1;
    while (b < part.regions.size() && part.regions[b].K0 == part.regions[a].K0) ++b;
    REQUIRE(b < part.regions.size());
    std::swap(swapped.regions[a].G, swapped.regions[b].G);
    std::swap(swapped.regions[a].w, swapped.regions[b].w);
    std::swap(swapped.regions[a].source, swapped.regions[b].source);
    std::swap(swapped.regions[a].center, swapped.regions[b].center);
    // Refused at the first facet whose multiplier source does not fit the swapped active set.
    CHECK_THROWS_WITH(used(swapped),
                      Catch::Contains("region 0: facet") && Catch::Contains("source multiplier out of range"));
    std::remove(po.file.c_str());
}
