// The explorer: its candidate formulations, the crane files it writes, the fidelity figures
// and an exploration of a made-up lab rig end to end.
#include "core/error.hpp"
#include "explore/auto.hpp"
#include "explore/explore.hpp"
#include "support/problems.hpp"
#include "support/scratch.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>

using namespace empcc;

namespace {
const std::string rig = EMPCC_SOURCE_DIR "/tests/data/lab_rig.json";
const std::string boxed_rig = EMPCC_SOURCE_DIR "/tests/data/lab_rig_box_at_limits.json";

// A run set of one plant and the scripts jog and reversal, with these sways while pressed and
// overshoots (one release per run).
RunSet runs_with(const CraneProblem& pb, const std::vector<double>& sway, const std::vector<double>& overshoot) {
    RunSet rs;
    rs.scripts = {{"jog", paper_jog_script()}, {"reversal", {{{1.0, 1}, {4.0, -1}, {7.0, 0}}, 15.0}}};
    rs.plants = {{"nominal", pb.crane}};
    for (std::size_t i = 0; i < sway.size(); ++i) {
        ScenarioRun r;
        r.metrics.sway_pressed = sway[i];
        r.metrics.releases = {{7.0, 1, overshoot[i], overshoot[i]}};
        rs.runs.push_back(r);
    }
    return rs;
}
}  // namespace

TEST_CASE("fit: the sway while pressed is bounded run by run against the full MPC's, beside the overshoot",
          "[explore]") {
    const CraneProblem pb = load_crane_problem(rig);  // dx_max 0.1 m: overshoot bound 7.5 mm
    const FitPolicy p;
    const RunSet ref = runs_with(pb, {0.04, 0.03}, {0.09, 0.08});
    const std::vector<std::string> names = run_names(ref);
    CHECK(names == std::vector<std::string>{"nominal/jog", "nominal/reversal"});
    // The jog sways as the full MPC, the reversal 0.05 rad against its 0.03: past 1.25 x 0.03 + 0.25 deg.
    const Fidelity swings = compare_runs(runs_with(pb, {0.04, 0.05}, {0.09, 0.08}), ref);
    const std::vector<FitBound> b = fit_bounds(swings, pb, names);
    REQUIRE(b.size() == 4);
    CHECK(b[1].name == "sway while pressed");
    CHECK(b[1].run == "nominal/reversal");
    CHECK(b[1].value == 0.05);
    CHECK(b[1].bound == Approx(p.sway_factor * 0.03 + p.sway_abs));
    CHECK_FALSE(b[1].kept());
    CHECK(b[0].kept());  // the overshoot matches
    CHECK_FALSE(all_kept(b));
    CHECK(deciding_bound(b).name == "sway while pressed");
    CHECK(deciding_bound(b).describe().find("EXCEEDED") != std::string::npos);
    // Within 1.25 x + 0.25 deg on both runs, but the reversal's stop 8 mm off: the overshoot decides.
    const Fidelity stops = compare_runs(runs_with(pb, {0.05, 0.04}, {0.09, 0.088}), ref);
    const std::vector<FitBound> s = fit_bounds(stops, pb, names);
    CHECK(s[1].kept());
    CHECK(s[0].run == "nominal/reversal");
    CHECK(s[0].value == Approx(0.008));
    CHECK_FALSE(s[0].kept());
    CHECK(deciding_bound(s).name == "overshoot gap");
    // Both within: kept, and the one nearest its bound decides.
    const std::vector<FitBound> k =
        fit_bounds(compare_runs(runs_with(pb, {0.05, 0.04}, {0.092, 0.08}), ref), pb, names);
    CHECK(all_kept(k));
    CHECK(deciding_bound(k).name == "sway while pressed");  // 0.04 of 0.0419 against 2 mm of 7.5
}

TEST_CASE("fit: the choice refuses a candidate that stops like the full MPC but swings further", "[explore]") {
    const CraneProblem pb = load_crane_problem(rig);
    ExploreResult res;
    res.crane = pb;
    res.flash_budget = 32768;
    res.run_names = {"nominal/jog", "nominal/reversal"};
    const auto candidate = [](const std::string& name, double gap, double sway, double sway_ref, std::size_t flash) {
        CandidateResult r;
        r.candidate.name = name;
        r.candidate.blocks = {5, 5};  // not the file's own formulation
        r.status = CandidateStatus::Generated;
        r.flash = flash;
        r.has_fidelity = true;
        r.fidelity.overshoot_gap = gap;
        r.fidelity.overshoot_gap_run = 1;
        r.fidelity.sway_run = 1;
        r.fidelity.sway_pressed_at = sway;
        r.fidelity.sway_pressed_ref_at = sway_ref;
        return r;
    };
    // Closest stop (1 mm) but 0.09 rad against the full MPC's 0.034 on the reversal; then one
    // 5 mm off that sways as the full MPC; then one over the budget.
    res.candidates = {candidate("stops", 0.001, 0.09, 0.034, 20000), candidate("sways", 0.005, 0.036, 0.034, 24000),
                      candidate("large", 0.0, 0.034, 0.034, 40000)};
    choose(res);
    CHECK(res.chosen == 1);
    CHECK(res.chosen_fits);
    // None keeps the fit: the one nearest its bounds, said so.
    res.candidates[1].fidelity.overshoot_gap = 0.02;  // 2.7 x the 7.5 mm bound; "stops" is 1.9 x its sway bound
    choose(res);
    CHECK(res.chosen == 0);
    CHECK_FALSE(res.chosen_fits);
    // The file's own formulation within the budget is chosen whatever its figures.
    res.candidates.push_back(candidate("own", 0.05, 0.2, 0.034, 30000));
    res.candidates.back().candidate.blocks.clear();
    choose(res);
    CHECK(res.chosen == 3);
    CHECK(res.chosen_fits);
    res.candidates.back().flash = 40000;  // over the budget: not
    choose(res);
    CHECK(res.chosen == 0);
    res.candidates.pop_back();

    // A family's jog target: the candidates whose paper jog stops within it come first, the fit
    // ordering among them. Both keep the fit; "stops" is closer, but its jog misses 2 cm.
    res.candidates[1].fidelity.overshoot_gap = 0.005;
    res.candidates[0].fidelity.sway_pressed_at = 0.036;
    res.candidates[0].fidelity.jog_gap_nominal = 0.03;
    res.candidates[1].fidelity.jog_gap_nominal = 0.004;
    choose(res);
    CHECK(res.chosen == 0);  // no target: the closer
    res.jog_gap_target = 0.02;
    choose(res);
    CHECK(res.chosen == 1);
    CHECK(res.chosen_fits);
    // Neither keeps the fit: the jog target still comes first.
    res.candidates[0].fidelity.overshoot_gap = 0.02;
    res.candidates[1].fidelity.overshoot_gap = 0.05;
    choose(res);
    CHECK(res.chosen == 1);
    CHECK_FALSE(res.chosen_fits);
    // Neither keeps the target: the fit's order as without one.
    res.candidates[1].fidelity.jog_gap_nominal = 0.025;
    choose(res);
    CHECK(res.chosen == 0);
}

TEST_CASE("fit: the limits may be passed by 0.5 % of the limit beyond the full MPC's own excess", "[explore]") {
    const CraneProblem pb = load_crane_problem(rig);  // 10 N, 0.5 m/s
    Fidelity f;
    f.velocity_excess_gap = 4.4e-4;  // 0.09 % of the limit: a clamp at a box face, the plant between samples
    CHECK(all_kept(fit_bounds(f, pb, {})));
    f.velocity_excess_gap = 0.003;  // 0.6 %
    CHECK_FALSE(all_kept(fit_bounds(f, pb, {})));
    CHECK(deciding_bound(fit_bounds(f, pb, {})).name == "cart velocity beyond the full MPC's excess");
    f.velocity_excess_gap = 0;
    f.force_excess_gap = 0.06;  // 0.6 % of 10 N
    CHECK(deciding_bound(fit_bounds(f, pb, {})).name == "force beyond the full MPC's excess");
    CHECK_FALSE(all_kept(fit_bounds(f, pb, {})));
}

TEST_CASE("explore: a crane whose own formulation fits gets it, counted as tables plus code", "[explore]") {
    const LoadedProblem lp = load_problem(boxed_rig);
    ExploreOptions opt;
    opt.max_candidates = 3;
    opt.tables = Tables::Tree;  // one representation at every budget (auto's depends on the budget)
    const ExploreResult a = explore(lp, opt);
    REQUIRE(a.chosen == 0);
    CHECK(a.chosen_fits);
    CHECK(a.candidates.size() == 1);  // the full MPC itself: nothing reduced is tried
    const CandidateResult& own = a.candidates[0];
    CHECK(own.candidate.as_written());
    const CodeBytes code = code_bytes(Real::Float, 4, CodeTarget::CortexM4F, own.lattice);
    CHECK(code.measured);
    CHECK(own.flash == own.tables + code.bytes);
    // A budget that holds the tables but not the code: the own formulation does not fit.
    opt.flash_budget = own.tables + code.bytes - 1;
    const ExploreResult b = explore(lp, opt);
    CHECK(b.candidates.size() > 1);
    for (const CandidateResult& r : b.candidates)
        if (b.chosen >= 0 && &r == &b.candidates[static_cast<std::size_t>(b.chosen)])
            CHECK(r.flash <= opt.flash_budget);
    CHECK(b.chosen != 0);
    // On the M0+ the float code carries libgcc's soft float: the same tables take more flash.
    opt.flash_budget = 32 * 1024;
    opt.target = CodeTarget::CortexM0Plus;
    const ExploreResult m0 = explore(lp, opt);
    CHECK(m0.candidates[0].tables == own.tables);
    CHECK(m0.candidates[0].flash == own.tables + code_bytes(Real::Float, 4, CodeTarget::CortexM0Plus, own.lattice).bytes);
    CHECK(code_bytes(Real::Float, 4, CodeTarget::CortexM0Plus, own.lattice).bytes > code.bytes);
    CHECK_FALSE(code_bytes(Real::Double, 4, CodeTarget::CortexM4F).measured);  // a stated bound
}

TEST_CASE("scripts: a load picked up off-centre swings from the start", "[explore]") {
    const CraneProblem pb = load_crane_problem(rig);
    const std::vector<NamedScript> all = builtin_scripts(pb);
    const auto swing =
        std::find_if(all.begin(), all.end(), [](const NamedScript& s) { return s.name == "swing_start"; });
    REQUIRE(swing != all.end());
    CHECK(swing->script.initial_sway == 0.05);
    const RunSet rs = run_closed_loops(
        pb, [] { return Controller([](const Eigen::Vector4d&) { return 0.0; }); }, 0.1, {*swing},
        {fidelity_plants(pb)[0]}, 1);
    const Trajectory& tr = rs.runs[0].trajectory;
    CHECK(tr.x.front()(2) == 0.05);
    double lowest = 0;
    for (const Vec4& x : tr.x) lowest = std::min(lowest, x(2));
    CHECK(lowest < -0.04);  // it swings through: a pendulum, lightly damped
}

TEST_CASE("explore: candidates are distinct reduced formulations of the file", "[explore]") {
    const CraneProblem pb = load_crane_problem(rig);
    const std::vector<Candidate> set = candidate_set(pb);
    REQUIRE(set.size() > 8);
    CHECK(set.front().as_written());
    std::set<std::string> names;
    for (const Candidate& c : set) {
        CHECK(names.insert(c.name).second);
        const CraneProblem r = apply_candidate(pb, c, pb.domain);
        CHECK(std::accumulate(r.mpc.blocks.begin(), r.mpc.blocks.end(), 0) == pb.mpc.c);
        CHECK(std::all_of(r.mpc.blocks.begin(), r.mpc.blocks.end(), [](int b) { return b >= 1; }));
        CHECK(r.mpc.velocity_steps.size() <= pb.mpc.velocity_steps.size());
        if (!c.as_written()) CHECK(describe_candidate(pb, c) != "the formulation as written");
    }
    // More velocity steps with the same blocking, or more blocks with the same steps, is larger.
    const Candidate b2v5{"b2-v5", {5, 5}, 5, 0, false, false}, b2v10{"b2-v10", {5, 5}, 10, 0, false, false},
        b3v5{"b3-v5", {4, 3, 3}, 5, 0, false, false}, b2v5s4{"b2-v5s4", {5, 5}, 5, 4, false, false};
    CHECK(dominates_in_size(b2v10, b2v5, pb));
    CHECK(dominates_in_size(b3v5, b2v5, pb));
    CHECK_FALSE(dominates_in_size(b2v5, b2v10, pb));
    CHECK_FALSE(dominates_in_size(Candidate{"b2-v5-env", {5, 5}, 5, 0, true, false}, b2v5, pb));  // another box
    // A sparse tail adds rows: steps 1-5, then 9, 13, ... up to p.
    const std::vector<int> tail = b2v5s4.velocity_steps(pb);
    CHECK(std::vector<int>(tail.begin(), tail.begin() + 7) == std::vector<int>{1, 2, 3, 4, 5, 9, 13});
    CHECK(tail.back() <= pb.mpc.p);
    CHECK(tail.back() + 4 > pb.mpc.p);
    CHECK(dominates_in_size(b2v5s4, b2v5, pb));
    CHECK_FALSE(dominates_in_size(b2v5s4, b2v10, pb));  // neither set contains the other
    CHECK_FALSE(dominates_in_size(b2v10, b2v5s4, pb));
    // The other tail: a twin of another formulation, never pruned against the first.
    const Candidate hold = other_tail(b2v5, pb);
    CHECK(hold.name == "b2-v5-hold");
    CHECK(apply_candidate(pb, hold, pb.domain).mpc.tail == Tail::Hold);
    CHECK(other_tail(hold, pb).name == "b2-v5");
    CHECK_FALSE(dominates_in_size(hold, b2v5, pb));
    // The operator's reference values: a twin too, with the file's tail and box.
    const Candidate w3 = operator_reference(b2v5);
    CHECK(w3.name == "b2-v5-w3");
    CHECK_FALSE(w3.as_written());
    CHECK(apply_candidate(pb, w3, pb.domain).mpc.reference == ReferenceHandling::Operator);
    CHECK(apply_candidate(pb, b2v5, pb.domain).mpc.reference == ReferenceHandling::Continuous);
    CHECK_FALSE(dominates_in_size(w3, b2v5, pb));
    CHECK_FALSE(dominates_in_size(b2v5, w3, pb));
    CHECK(dominates_in_size(operator_reference(b2v5s4), w3, pb));
    CHECK(describe_candidate(pb, w3).find("operator's values 0 and +-alpha") != std::string::npos);
}

TEST_CASE("explore: the chosen crane file reads back as the candidate's problem", "[explore]") {
    const CraneProblem pb = load_crane_problem(rig);
    ParamBox env = pb.domain;
    env.lo(3) = -0.4;
    env.hi(3) = 0.4;
    const CraneProblem r = apply_candidate(pb, {"b3-v5-env-w3", {4, 3, 3}, 5, 0, true, false, true}, env);
    const CraneProblem back = parse_crane_problem(crane_file_text(r, "test"), "chosen.json");
    CHECK(back.mpc.reference == ReferenceHandling::Operator);
    CHECK(back.mpc.blocks == r.mpc.blocks);
    CHECK(back.mpc.velocity_steps == std::vector<int>{1, 2, 3, 4, 5});
    CHECK(back.domain.lo == env.lo);
    CHECK(back.domain.hi == env.hi);
    CHECK(back.crane.l == pb.crane.l);
    CHECK(back.dx_max == pb.dx_max);
}

TEST_CASE("explore: a crane file written back keeps its hoist section", "[explore]") {
    CraneProblem pb = load_crane_problem(rig);
    const CraneProblem without = parse_crane_problem(crane_file_text(pb, "test"), "chosen.json");
    CHECK_FALSE(without.hoist.has_value());
    pb.hoist = HoistSettings{0.5 * pb.crane.l, 2 * pb.crane.l, 0.25, 0.125};
    const CraneProblem back = parse_crane_problem(crane_file_text(pb, "test"), "chosen.json");
    REQUIRE(back.hoist.has_value());
    CHECK(back.hoist->l_min == pb.hoist->l_min);
    CHECK(back.hoist->l_max == pb.hoist->l_max);
    CHECK(back.hoist->v_max == 0.25);
    CHECK(back.hoist->a_max == 0.125);
    CHECK(kept_fields_differing(pb, back).empty());
    CHECK(kept_fields_differing(pb, without) == std::vector<std::string>{"hoist absent, the file's present"});
    CraneProblem slower = back;
    slower.hoist->v_max = 0.2;
    CHECK(kept_fields_differing(pb, slower) ==
          std::vector<std::string>{"hoist.v_max = 0.20000000000000001, the file's 0.25"});
}

TEST_CASE("explore: w1 restricted to the operator's values: the same online loop in smaller tables", "[explore]") {
    const LoadedProblem lp = load_problem(rig);
    const Candidate c{"b5f-v5", {1, 1, 2, 3, 3}, 5, 0, false, false, false};
    const LoadedProblem cont = reformulated(lp, apply_candidate(lp.crane, c, lp.crane.domain));
    const LoadedProblem ops = reformulated(lp, apply_candidate(lp.crane, operator_reference(c), lp.crane.domain));
    REQUIRE(ops.levels.active());
    CHECK(ops.mpqp.H == cont.mpqp.H);  // the online QP is the same
    CHECK(ops.mpqp.F == cont.mpqp.F);
    GenerateOptions trees;  // the levels' tables against the continuous one's, both trees
    trees.tables = Tables::Tree;
    const GenerateResult a = generate_controller(cont, trees);
    const GenerateResult b = generate_controller(ops, trees);
    WARN("b5f-v5 on the lab rig's box: " << a.bytes.total() << " B continuous, " << b.bytes.total() << " B operator");
    CHECK(b.bytes.total() < a.bytes.total());
    // Three level partitions, lifted: each region lies in one slab and its law ignores w1.
    std::size_t per_slab[3] = {0, 0, 0};
    for (const CriticalRegion& r : b.partition.regions) {
        CHECK(r.K0(3) == 0);
        for (std::size_t i = 0; i < 3; ++i) {
            const auto [lo, hi] = ops.levels.slab(i, ops.mpqp.theta_box);
            if (r.center(3) > lo && r.center(3) < hi) ++per_slab[i];
        }
    }
    CHECK(per_slab[0] + per_slab[1] + per_slab[2] == b.partition.regions.size());
    CHECK(per_slab[0] > 0);
    CHECK(per_slab[0] == per_slab[2]);  // the +-alpha problems mirror each other
}

TEST_CASE("explore: a formulation compared with itself has no gaps; the error plant differs", "[explore]") {
    const CraneProblem pb = load_crane_problem(rig);
    const std::vector<NamedScript> scripts = {builtin_scripts(pb)[0]};
    const std::vector<NamedPlant> plants = fidelity_plants(pb);
    CHECK(plants[1].crane.mC > pb.crane.mC);
    CHECK(plants[1].crane.l < pb.crane.l);
    const RunSet ref = run_online_mpc(pb, scripts, plants, 2, BoxClamp::None);
    const Fidelity self = compare_runs(ref, ref);
    CHECK(self.overshoot_gap == 0);
    CHECK(self.du_max == 0);
    CHECK(self.force_excess <= 1e-9);
    CHECK(self.velocity_excess_gap == 0);
    RunSet worse = ref;  // a controller exceeding the velocity limit 0.01 m/s more on one run
    worse.runs[1].metrics.velocity_excess += 0.01;
    CHECK(compare_runs(worse, ref).velocity_excess_gap == Approx(0.01).margin(1e-12));
    CHECK(self.overshoot > 0.5 * pb.dx_max);  // the jog stops near dx_max
    CHECK(self.overshoot < 1.5 * pb.dx_max);
}

TEST_CASE("explore: the lab rig gets a controller within 32 KiB, the same one again from the cache", "[explore]") {
    const LoadedProblem lp = load_problem(rig);
    ExploreOptions opt;
    opt.max_candidates = 5;  // the file's own formulation and the four cheapest reductions
    opt.solve_time_limit = 5;  // the file's own c = 10 formulation stops here: "too large"
    opt.cache_dir = (empcc_test::scratch_dir() / "test_explore_cache").string();
    std::filesystem::remove_all(opt.cache_dir);
    const ExploreResult a = explore(lp, opt);
    REQUIRE(a.chosen >= 0);
    const CandidateResult& c = a.candidates[static_cast<std::size_t>(a.chosen)];
    CHECK(c.flash <= 32 * 1024);
    // Chosen within the fit: every bound kept; else the closest, said so in the table.
    CHECK(all_kept(candidate_bounds(a, c)) == a.chosen_fits);
    CHECK(explore_markdown(a).find(a.chosen_fits ? "**(chosen)**" : "**(chosen, outside the fit)**") !=
          std::string::npos);
    const ExploreResult b = explore(lp, opt);  // every candidate from the cache
    CHECK(b.chosen == a.chosen);
    REQUIRE(b.candidates.size() == a.candidates.size());
    for (std::size_t i = 0; i < a.candidates.size(); ++i) {
        CHECK(b.candidates[i].status == a.candidates[i].status);
        CHECK(b.candidates[i].flash == a.candidates[i].flash);
        CHECK(b.candidates[i].fidelity.du_rms == a.candidates[i].fidelity.du_rms);
    }
    std::filesystem::remove_all(opt.cache_dir);
}

TEST_CASE("explore: operator scripts from a file replace the built-in ones", "[explore]") {
    const std::string path = (empcc_test::scratch_dir() / "test_explore_scripts.json").string();
    std::ofstream(path)
        << R"({"scripts": [{"name": "jog", "t_end": 6, "events": [{"t": 1, "button": "forward"}, {"t": 3, "button": "release"}]},
                                          {"name": "nudge", "t_end": 4, "events": [{"t": 0.5, "button": "backward"}, {"t": 0.7, "button": "release"}]}]})";
    const std::vector<NamedScript> scripts = read_operator_scripts(path);
    REQUIRE(scripts.size() == 2);
    CHECK(scripts[1].name == "nudge");
    CHECK(scripts[1].script.events[0].direction == -1);
    const LoadedProblem lp = load_problem(rig);
    ExploreOptions opt;
    opt.scripts = scripts;
    opt.max_candidates = 2;
    opt.solve_time_limit = 5;
    const ExploreResult r = explore(lp, opt);
    CHECK(r.run_names == std::vector<std::string>{"nominal/jog", "nominal/nudge", "errors/jog", "errors/nudge"});

    std::ofstream(path)
        << R"({"scripts": [{"name": "a", "t_end": 5, "events": []}, {"name": "a", "t_end": 5, "events": []}]})";
    CHECK_THROWS_WITH(read_operator_scripts(path), Catch::Contains("scripts[1].name = \"a\": used twice"));
    std::ofstream(path) << R"({"scripts": [{"name": "a", "t_end": 5, "events": [{"t": 9, "button": "forward"}]}]})";
    CHECK_THROWS_WITH(read_operator_scripts(path), Catch::Contains("scripts[0].events[0].t = 9"));
    std::ofstream(path) << R"({"scripts": []})";
    CHECK_THROWS_AS(read_operator_scripts(path), InputError);
    std::filesystem::remove(path);
}

TEST_CASE("explore: an operator-reference twin whose box cannot hold +-alpha is recorded as failed, the search goes on",
          "[explore]") {
    CraneProblem pb = load_crane_problem(rig);
    pb.domain.lo(3) = -0.02;  // every formulation's alpha (0.38 m/s as written) lies outside this w1 range
    pb.domain.hi(3) = 0.02;
    const LoadedProblem lp = crane_problem(rig, pb);
    ExploreOptions opt;
    opt.max_candidates = 3;
    opt.solve_time_limit = 5;
    opt.flash_budget = 200;  // every generated candidate is over it, so the twins are tried
    ExploreResult res;
    REQUIRE_NOTHROW(res = explore(lp, opt));
    std::size_t failed_twins = 0;
    for (const CandidateResult& c : res.candidates)
        if (c.candidate.operator_reference && !c.candidate.envelope_box) {
            CHECK(c.status == CandidateStatus::Failed);
            CHECK_THAT(c.note, Catch::Contains("must hold -alpha and alpha"));
            ++failed_twins;
        }
    CHECK(failed_twins > 0);
}

TEST_CASE("generate: a table-byte limit stops the solve once the laws found cannot fit", "[explore]") {
    // The paper crane with c = 5 has 22,525 regions (test_mpqp); 4000 bytes hold ~60 laws.
    const LoadedProblem lp = crane_problem(EMPCC_SOURCE_DIR "/examples/paper_crane.json", test::paper_crane(5));
    GenerateOptions go;
    go.max_table_bytes = 4000;
    try {
        generate_controller(lp, go);
        FAIL("no TablesTooLarge");
    } catch (const TablesTooLarge& e) {
        const std::string what = e.what();
        INFO(what);
        // The stop hook's message (the check after a whole solve names the regions instead), with the
        // one law past the cap: the same text whatever the threads' timing.
        const std::string head = "its solve stopped when its regions carried ";
        const std::size_t at = what.find(head);
        REQUIRE(at != std::string::npos);
        const std::size_t laws = std::stoul(what.substr(at + head.size()));
        const std::size_t over = what.find("over the ");
        REQUIRE(over != std::string::npos);
        CHECK(laws == std::stoul(what.substr(over + 9)) + 1);
    }
}

TEST_CASE("generate_auto: the file's own formulation unless it is too large or a budget is asked for", "[explore]") {
    const LoadedProblem boxed = load_problem(boxed_rig);
    AutoOptions o;
    o.explore.max_candidates = 3;
    o.explore.solve_time_limit = 5;
    o.cache_dir = (empcc_test::scratch_dir() / "test_generate_auto_cache").string();
    std::filesystem::remove_all(o.cache_dir);
    CHECK_FALSE(auto_budget(boxed, o).has_value());  // estimated small: no exploration
    const AutoController own = generate_auto(boxed, o);
    CHECK_FALSE(own.explored());
    CHECK(own.generated().partition.regions.size() > 0);
    // The paper's crane as written (c = 50) is estimated too large: explored within 32 KiB, said so.
    const LoadedProblem rig_lp = load_problem(EMPCC_SOURCE_DIR "/examples/paper_crane.json");
    std::string said;
    o.notice = [&said](const std::string& line) { said += line; };
    REQUIRE(auto_budget(rig_lp, o).has_value());
    CHECK(*auto_budget(rig_lp, o) == ExploreOptions{}.flash_budget);
    CHECK(said.find("too large to be explicit") != std::string::npos);
    o.exact = true;  // the file's own whatever its size: no budget
    CHECK_FALSE(auto_budget(rig_lp, o).has_value());
    // With a budget the box-at-limits rig is explored, and its own formulation chosen.
    o.exact = false;
    o.flash_budget = 32768;
    const AutoController budgeted = generate_auto(boxed, o);
    REQUIRE(budgeted.explored());
    REQUIRE(budgeted.budgeted->fits());
    CHECK(budgeted.budgeted->chosen().candidate.as_written());
    CHECK(budgeted.generated().bytes.total() == own.generated().bytes.total());
    std::filesystem::remove_all(o.cache_dir);
}
