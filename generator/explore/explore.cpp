#include "explore/explore.hpp"

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/gnuplot.hpp"
#include "core/hash.hpp"
#include "core/json_input.hpp"
#include "core/sampling.hpp"
#include "core/text.hpp"
#include "crane/qp.hpp"
#include "emit/emit.hpp"
#include "engine/sampled_check.hpp"
#include "numerics/dual_qp.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <iterator>
#include <tuple>
#include <utility>
#include <sstream>

namespace empcc {

LoadedProblem reformulated(const LoadedProblem& base, const CraneProblem& pb) { return crane_problem(base.path, pb); }

std::vector<FitBound> candidate_bounds(const ExploreResult& res, const CandidateResult& r) {
    return fit_bounds(r.fidelity, res.crane, res.run_names);
}

std::string SizeEstimate::describe() const {
    return std::to_string(distinct) + " distinct active sets in " + std::to_string(samples) + " samples";
}

// The dual QP's optimal active sets (a lower bound on the regions, and how fast new ones
// still appear).
void record_sizes(const GenerateResult& g, CandidateResult& r) {
    r.regions = g.partition.regions.size();
    r.merged = g.info.merged_regions;
    r.laws = g.first_move.laws.size();
    r.nodes = g.tree.nodes.size();
    r.depth = static_cast<std::size_t>(g.tree.depth);
    r.flash = g.bytes.total();
    r.tables = g.bytes.tables();
    r.lattice = g.emitted_lattice;
}

namespace {

SizeEstimate estimate_one(const MpQP& qp, const ExploreOptions& opt) {
    const DualQP dual(qp.H, qp.A);
    std::set<std::vector<int>> seen;
    for (const Eigen::VectorXd& th : random_points(qp.theta_box, opt.estimate_samples, seeds::explore_estimate)) {
        const DualQP::Result r = dual.solve(qp.f + qp.F * th, qp.b + qp.S * th);
        if (r.feasible) seen.insert(r.working);
    }
    SizeEstimate e;
    e.distinct = seen.size();
    e.samples = opt.estimate_samples;
    e.too_large = static_cast<double>(e.distinct) > opt.too_large_fraction * static_cast<double>(e.samples);
    return e;
}

}  // namespace

SizeEstimate estimate_size(const LoadedProblem& problem, const ExploreOptions& opt) {
    if (!problem.levels.active()) return estimate_one(problem.mpqp, opt);
    SizeEstimate sum;
    for (std::size_t i = 0; i < problem.levels.values.size(); ++i) {
        const SizeEstimate e = estimate_one(level_problem(problem, i), opt);
        sum.distinct += e.distinct;
        sum.samples += e.samples;
        sum.too_large = sum.too_large || e.too_large;
    }
    return sum;
}

namespace {

using nlohmann::json;

std::string num(double v, const char* fmt = "%.3g") {
    if (std::isnan(v)) return "never";
    char b[32];
    std::snprintf(b, sizeof b, fmt, v);
    return b;
}

void say(const ExploreOptions& opt, const std::string& line) {
    if (opt.progress) opt.progress(line);
}

// The box the scripts visit under the full MPC, 20 % wider; w1 only takes 0 and +-alpha, so its
// interval is +-1.05 alpha. Not clipped to the file's box: model errors carry the cart past
// its velocity limit and the sway past a default box, and an explicit controller clamps theta
// into its box, which there would hide the excess from the law that corrects it.
ParamBox envelope_box(const RunSet& ref, const CraneProblem& pb) {
    ParamBox box = pb.domain;
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const ScenarioRun& r : ref.runs)
        for (const Vec4& x : r.trajectory.x) m = m.cwiseMax(x.tail<3>().cwiseAbs());
    for (int i = 0; i < 3; ++i) {  // at least 5 % of the file's box, should a state never move
        const double h = std::max(1.2 * m(i), 0.05 * (pb.domain.hi(i) - pb.domain.lo(i)) / 2);
        box.lo(i) = -h;
        box.hi(i) = h;
    }
    box.lo(3) = -1.05 * ref.alpha;
    box.hi(3) = 1.05 * ref.alpha;
    return box;
}

void generate_cost(const LoadedProblem& lp, const ExploreOptions& opt, CandidateResult& r) {
    GenerateOptions go;
    go.prefix = "explore";
    go.real = opt.real;
    go.target = opt.target;
    go.tables = opt.tables;
    go.max_operations = opt.max_operations;
    go.flash_budget = opt.flash_budget;
    go.partition.threads = opt.threads;
    go.partition.time_limit = opt.solve_time_limit;
    // Past this it would be pruned anyway: no need to merge and build its tree.
    go.max_table_bytes = static_cast<std::size_t>(opt.prune_factor * static_cast<double>(opt.flash_budget));
    const auto t0 = std::chrono::steady_clock::now();
    try {
        const GenerateResult g = generate_controller(lp, go);
        r.status = CandidateStatus::Generated;
        record_sizes(g, r);
        r.tables_over_budget = r.flash > opt.flash_budget;
    } catch (const TablesTooLarge& e) {
        r.status = CandidateStatus::TooLarge;
        r.note = e.what();
        r.tables_over_budget = true;
    } catch (const LimitReached& e) {
        r.status = CandidateStatus::TooLarge;
        r.note = e.what();
    } catch (const NumericalError& e) {
        r.status = CandidateStatus::Failed;
        r.note = e.what();
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The figures by name, for the cache and the JSON table (NaN, e.g. a t95 never reached, as null).
constexpr std::pair<const char*, double Fidelity::*> fidelity_fields[] = {
    {"overshoot_gap", &Fidelity::overshoot_gap},
    {"overshoot", &Fidelity::overshoot},
    {"du_max", &Fidelity::du_max},
    {"du_rms", &Fidelity::du_rms},
    {"steady_shortfall", &Fidelity::steady_shortfall},
    {"sway_jog", &Fidelity::sway_jog},
    {"residual_sway", &Fidelity::residual_sway},
    {"t95", &Fidelity::t95},
    {"force_excess", &Fidelity::force_excess},
    {"velocity_excess", &Fidelity::velocity_excess},
    {"jog_gap_nominal", &Fidelity::jog_gap_nominal},
    {"jog_gap_errors", &Fidelity::jog_gap_errors},
    {"force_excess_gap", &Fidelity::force_excess_gap},
    {"velocity_excess_gap", &Fidelity::velocity_excess_gap},
    {"overshoot_gap_run", &Fidelity::overshoot_gap_run},
    {"sway_run", &Fidelity::sway_run},
    {"sway_pressed_at", &Fidelity::sway_pressed_at},
    {"sway_pressed_ref_at", &Fidelity::sway_pressed_ref_at},
};

json fidelity_json(const Fidelity& f) {
    json j = json::object();
    for (const auto& [name, field] : fidelity_fields) j[name] = std::isnan(f.*field) ? json(nullptr) : json(f.*field);
    return j;
}

Fidelity fidelity_of(const json& j) {
    Fidelity f;
    for (const auto& [name, field] : fidelity_fields)
        f.*field = j.at(name).is_null() ? std::nan("") : j.at(name).get<double>();
    return f;
}

const char* status_name(CandidateStatus s) {
    switch (s) {
        case CandidateStatus::Generated:
            return "generated";
        case CandidateStatus::TooLarge:
            return "too large";
        case CandidateStatus::Pruned:
            return "pruned";
        case CandidateStatus::Failed:
            return "failed";
    }
    return "?";
}

CandidateStatus status_of(const std::string& s) {
    for (CandidateStatus c : {CandidateStatus::Generated, CandidateStatus::TooLarge, CandidateStatus::Pruned})
        if (s == status_name(c)) return c;
    return CandidateStatus::Failed;
}

// The sizes by name, for the cache and the JSON table.
constexpr std::pair<const char*, std::size_t CandidateResult::*> size_fields[] = {
    {"estimate", &CandidateResult::estimate}, {"regions", &CandidateResult::regions},
    {"merged", &CandidateResult::merged},     {"laws", &CandidateResult::laws},
    {"nodes", &CandidateResult::nodes},       {"depth", &CandidateResult::depth},
    {"flash", &CandidateResult::flash},       {"tables", &CandidateResult::tables},
};

json result_json(const CandidateResult& r) {
    json j = {{"name", r.candidate.name}, {"description", r.description}, {"status", status_name(r.status)},
              {"note", r.note},           {"seconds", r.seconds},         {"tables_over_budget", r.tables_over_budget}};
    for (const auto& [name, field] : size_fields) j[name] = r.*field;
    j["representation"] = r.lattice ? "lattice" : "tree";
    if (r.has_fidelity) j["fidelity"] = fidelity_json(r.fidelity);
    return j;
}

void read_result(const json& j, CandidateResult& r) {
    r.status = status_of(j.at("status"));
    r.note = j.at("note");
    r.seconds = j.at("seconds");
    for (const auto& [name, field] : size_fields) r.*field = j.at(name).get<std::size_t>();
    r.tables_over_budget = j.value("tables_over_budget", false);
    r.lattice = j.value("representation", "tree") == "lattice";
    r.has_fidelity = j.contains("fidelity");
    if (r.has_fidelity) r.fidelity = fidelity_of(j.at("fidelity"));
}

// The scripts in a few bytes, for the cache key.
std::string scripts_hash(const std::vector<NamedScript>& scripts) {
    std::string text;
    char b[64];
    for (const NamedScript& s : scripts) {
        text += s.name + "|";
        std::snprintf(b, sizeof b, "%.17g|%.17g|", s.script.t_end, s.script.initial_sway);
        text += b;
        for (const ButtonEvent& e : s.script.events) {
            std::snprintf(b, sizeof b, "%.17g:%d|", e.t, e.direction);
            text += b;
        }
    }
    return text_hash(text).substr(0, 8);
}

// The cache file of a candidate: the input file's hash, this empcc's version and the limits
// are part of its name, so a changed file, tool or limit starts afresh. The entry records its
// key too (cache_key), so an entry copied under another name is not read.
std::string cache_path(const ExploreOptions& opt, const std::string& hash, const std::string& name) {
    char limits[96];
    constexpr int format = 9;  // of the entries: raise when what they measure changes (9: the representation)
    // The table-byte cap makes "too large" depend on the budget: part of the key.
    std::snprintf(limits, sizeof limits, "-f%d-%s-%s-%s-o%zu-t%g-s%zu-b%.0f", format, real_name(opt.real),
                  target_name(opt.target), tables_name(opt.tables), opt.max_operations, opt.solve_time_limit,
                  opt.estimate_samples, opt.prune_factor * static_cast<double>(opt.flash_budget));
    return (std::filesystem::path(opt.cache_dir) / (hash + "-v" + generator_version + limits + "-" + name + ".json"))
        .string();
}

json cache_key(const std::string& path, const std::string& name) {
    return {{"entry", std::filesystem::path(path).filename().string()},
            {"candidate", name},
            {"version", generator_version}};
}

bool load_cached(const std::string& path, const std::string& name, CandidateResult& r) {
    std::ifstream in(path);
    if (!in) return false;
    try {
        const json j = json::parse(in);
        if (j.at("key") != cache_key(path, name)) return false;  // another entry's content: measured again
        read_result(j, r);
        return true;
    } catch (const json::exception&) {
        return false;  // a damaged cache entry is recomputed
    }
}

void store_cached(const std::string& path, const std::string& name, const CandidateResult& r) {
    make_directories(std::filesystem::path(path).parent_path().string());
    json j = result_json(r);
    j["key"] = cache_key(path, name);
    write_file(path, dump_json(j, 1) + "\n");
}

// The part of a cache entry's name that depends on the input: its file and the scripts.
std::string input_key(const LoadedProblem& problem, const std::vector<NamedScript>& scripts) {
    return file_hash(problem.path) + "-" + scripts_hash(scripts);
}

bool in_budget(const CandidateResult& r, std::size_t budget) {
    return r.status == CandidateStatus::Generated && r.flash <= budget;
}

// Within the budget, and the closed loop within every fit bound of the full MPC's; the file's own
// formulation is the full MPC, and admissible whenever it fits (its explicit controller differs
// from the online MPC only by clamping theta into the file's box, which the file chose).
bool admissible(const ExploreResult& res, const CandidateResult& r) {
    if (!in_budget(r, res.flash_budget)) return false;
    if (r.candidate.as_written()) return true;
    return r.has_fidelity && all_kept(candidate_bounds(res, r));
}

// Whether r's paper jog misses ExploreOptions::jog_gap_target (false when there is none).
bool misses_jog_target(const ExploreResult& res, const CandidateResult& r) {
    return res.jog_gap_target > 0 && !(r.fidelity.jog_gap_nominal <= res.jog_gap_target);
}

// Closest to the full MPC first: the jog target kept, then the smallest overshoot gap (at 0.1 mm),
// the force difference, the flash.
std::tuple<bool, double, double, std::size_t> choice_key(const ExploreResult& res, const CandidateResult& r) {
    return std::make_tuple(misses_jog_target(res, r), std::round(r.fidelity.overshoot_gap * 1e4), r.fidelity.du_rms,
                           r.flash);
}

// Nothing admissible: the jog target kept, then the candidate within the budget nearest to
// keeping its bounds (the smallest deciding ratio), then choice_key's order.
std::tuple<bool, double, double, double, std::size_t> fallback_key(const ExploreResult& res,
                                                                  const CandidateResult& r) {
    const auto [jog, gap, du, flash] = choice_key(res, r);
    return std::make_tuple(jog, deciding_bound(candidate_bounds(res, r)).ratio(), gap, du, flash);
}

// The candidates in the order of choice: the admissible ones (the file's own first, then
// choice_key), or when there are none those within the budget with figures (fallback_key).
// Sets chosen_fits.
std::vector<int> ranked(const ExploreResult& res, bool& fit) {
    std::vector<int> idx;
    for (std::size_t i = 0; i < res.candidates.size(); ++i)
        if (admissible(res, res.candidates[i])) idx.push_back(static_cast<int>(i));
    fit = !idx.empty();
    const auto& c = res.candidates;
    if (fit) {
        std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
            const CandidateResult &x = c[static_cast<std::size_t>(a)], &y = c[static_cast<std::size_t>(b)];
            if (x.candidate.as_written() != y.candidate.as_written()) return x.candidate.as_written();
            return choice_key(res, x) < choice_key(res, y);
        });
        return idx;
    }
    for (std::size_t i = 0; i < c.size(); ++i)
        if (in_budget(c[i], res.flash_budget) && c[i].has_fidelity) idx.push_back(static_cast<int>(i));
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) {
        return fallback_key(res, c[static_cast<std::size_t>(a)]) < fallback_key(res, c[static_cast<std::size_t>(b)]);
    });
    return idx;
}

}  // namespace

void choose(ExploreResult& res) {
    const std::vector<int> order = ranked(res, res.chosen_fits);
    res.chosen = order.empty() ? -1 : order.front();
}

namespace {

// Estimate, then (unless pruned or too large) the controller and the closed loop.
void evaluate(const LoadedProblem& base, const CraneProblem& cpb, const RunSet& ref, const ExploreOptions& opt,
              CandidateResult& r) {
    LoadedProblem lp;
    SizeEstimate e;
    try {
        lp = reformulated(base, cpb);
        e = estimate_size(lp, opt);
    } catch (const InputError& err) {  // e.g. an operator reference whose box's w1 range does not hold +-alpha
        r.status = CandidateStatus::Failed;
        r.note = err.what();
        return;
    }
    r.estimate = e.distinct;
    if (e.too_large) {
        r.status = CandidateStatus::TooLarge;
        r.note = "estimate: " + e.describe() + ", so regions >> samples";
    } else {
        say(opt, r.candidate.name + ": estimate " + e.describe() + "; generating (solve limit " +
                     num(opt.solve_time_limit, "%g") + " s)");
        generate_cost(lp, opt, r);
    }
    if (r.status != CandidateStatus::Generated) return;
    try {
        r.fidelity = compare_runs(run_online_mpc(cpb, ref.scripts, ref.plants, opt.threads, BoxClamp::Clamp), ref);
        r.has_fidelity = true;
    } catch (const NumericalError& e) {  // e.g. the loop reaches a state where its QP is infeasible
        r.status = CandidateStatus::Failed;
        r.note = std::string("closed loop: ") + e.what();
    }
}

// r is pruned when it is at least as large as a candidate that was too large, or whose flash
// already took more than prune_factor (1.5) times the budget (it grows with blocks and velocity
// steps).
void prune(const std::vector<CandidateResult>& done, const CraneProblem& pb, const ExploreOptions& opt,
           CandidateResult& r) {
    for (const CandidateResult& prev : done) {
        const bool too_large = prev.status == CandidateStatus::TooLarge;
        const bool over_budget =
            prev.status == CandidateStatus::Generated &&
            static_cast<double>(prev.flash) > opt.prune_factor * static_cast<double>(opt.flash_budget);
        if ((too_large || over_budget) && dominates_in_size(r.candidate, prev.candidate, pb)) {
            r.status = CandidateStatus::Pruned;
            r.note = "at least as large as " + prev.candidate.name +
                     (too_large ? ", which is too large"
                                : ", whose tables exceed " + num(opt.prune_factor, "%g") + "x the budget");
            return;
        }
    }
}

// The first n in the order of choice (ranked).
std::vector<int> best_fitting(const ExploreResult& res, std::size_t n) {
    bool fit = false;
    std::vector<int> idx = ranked(res, fit);
    if (idx.size() > n) idx.resize(n);
    return idx;
}

constexpr std::size_t tail_trials = 3;  // how many of the closest candidates also try the other tail

// The first (cheapest) candidates whose tables did not fit the budget, at most n: their twins
// with w1 restricted to the operator's values hold the same closed loop in smaller tables.
std::vector<int> over_budget(const std::vector<CandidateResult>& rs, std::size_t n) {
    std::vector<int> idx;
    for (std::size_t i = 0; i < rs.size() && idx.size() < n; ++i)
        if (rs[i].tables_over_budget && !rs[i].candidate.operator_reference) idx.push_back(static_cast<int>(i));
    return idx;
}

constexpr std::size_t level_trials = 4;  // how many of those also try the operator's reference values

// One candidate: from the cache, or known too large, or pruned against those done, or measured.
struct Search {
    const LoadedProblem& problem;
    const RunSet& ref;
    const ExploreOptions& opt;
    const std::string& hash;
    const ExploreResult& done;

    CandidateResult run(const Candidate& c) const {
        const CraneProblem& pb = problem.crane;
        CandidateResult r;
        r.candidate = c;
        r.description = describe_candidate(pb, c);
        const std::string cache = opt.cache_dir.empty() ? "" : cache_path(opt, hash, c.name);
        const bool cached = !cache.empty() && load_cached(cache, c.name, r);
        const bool known_too_large = !cached && c.as_written() && !opt.own_too_large.empty();
        if (known_too_large) {
            r.status = CandidateStatus::TooLarge;
            r.note = opt.own_too_large;
        }
        if (!cached && !known_too_large) prune(done.candidates, pb, opt, r);
        if (!cached && !known_too_large && r.status != CandidateStatus::Pruned) {
            evaluate(problem, apply_candidate(pb, c, done.envelope), ref, opt, r);
            if (!cache.empty()) store_cached(cache, c.name, r);
        }
        say(opt, c.name + ": " + status_name(r.status) +
                     (r.status == CandidateStatus::Generated ? ", " + std::to_string(r.flash) + " bytes" : "") +
                     (cached ? " (cached)" : ""));
        return r;
    }
};

}  // namespace

ExploreResult explore(const LoadedProblem& problem, const ExploreOptions& opt) {
    if (!problem.is_crane()) throw InputError(problem.path + ": explore needs a crane file");
    const CraneProblem& pb = problem.crane;
    ExploreResult out;
    out.source = problem.path;
    out.flash_budget = opt.flash_budget;
    out.jog_gap_target = opt.jog_gap_target;
    out.real = opt.real;
    out.target = opt.target;
    out.crane = pb;
    say(opt, "reference: the full formulation's online MPC on every script and plant");
    const std::vector<NamedScript> scripts = opt.scripts.empty() ? builtin_scripts(pb) : opt.scripts;
    for (const NamedScript& s : scripts) refuse_hoist_events(s.script, pb, "explore");
    const RunSet ref = run_online_mpc(pb, scripts, fidelity_plants(pb), opt.threads, BoxClamp::None);
    out.reference = figures_of(ref);
    for (const ScenarioRun& run : ref.runs) out.reference_runs.push_back(run.metrics);
    out.run_names = run_names(ref);
    out.envelope = envelope_box(ref, pb);
    out.reference_loops = ref;
    const std::string hash = input_key(problem, scripts);
    std::vector<Candidate> set = candidate_set(pb);
    if (opt.max_candidates > 0 && set.size() > opt.max_candidates) set.resize(opt.max_candidates);
    const Search search{problem, ref, opt, hash, out};
    for (const Candidate& c : set) {
        out.candidates.push_back(search.run(c));
        // The file's own formulation within the budget is the full MPC itself: nothing reduced
        // can come closer.
        if (c.as_written() && in_budget(out.candidates.back(), opt.flash_budget)) {
            say(opt, "the file's own formulation fits " + std::to_string(opt.flash_budget) +
                         " bytes: no reduced one is tried");
            choose(out);
            return out;
        }
    }
    // The tail knob on the closest few only: it changes the closed loop, not the size class.
    for (int i : best_fitting(out, tail_trials))
        out.candidates.push_back(search.run(other_tail(out.candidates[static_cast<std::size_t>(i)].candidate, pb)));
    // The reference knob where the tables were too large: it changes the size, not the loop.
    for (int i : over_budget(out.candidates, level_trials))
        out.candidates.push_back(search.run(operator_reference(out.candidates[static_cast<std::size_t>(i)].candidate)));
    choose(out);
    return out;
}

namespace {

bool close(double a, double b, double rel, double abs) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)) + abs;
}

// The first figure that differs (an index into fidelity_fields), -1 when none does (see
// settle_chosen for the tolerances).
int differing_figure(const Fidelity& cached, const Fidelity& measured) {
    // t95 moves in steps of Ts and the header states neither it nor sway_jog nor the overshoot.
    constexpr double Fidelity::*unstated[] = {&Fidelity::t95, &Fidelity::sway_jog, &Fidelity::overshoot};
    for (std::size_t i = 0; i < std::size(fidelity_fields); ++i) {
        const auto field = fidelity_fields[i].second;
        if (std::find(std::begin(unstated), std::end(unstated), field) != std::end(unstated)) continue;
        const bool gap = field == &Fidelity::overshoot_gap;
        if (!close(cached.*field, measured.*field, gap ? 0 : 1e-3, gap ? 1e-4 : 1e-6)) return static_cast<int>(i);
    }
    return -1;
}

}  // namespace

bool settle_chosen(ExploreResult& res, const LoadedProblem& problem, const ExploreOptions& opt,
                   const Fidelity& measured, const CandidateResult& generated) {
    CandidateResult& r = res.candidates.at(static_cast<std::size_t>(res.chosen));
    std::string why;
    for (const auto& [name, field] : size_fields)
        if (field != &CandidateResult::estimate && r.*field != generated.*field && why.empty())
            why = name + std::string(" ") + std::to_string(r.*field) + " differs from its controller's, " +
                  std::to_string(generated.*field);
    const int differs = differing_figure(r.fidelity, measured);
    if (why.empty() && differs >= 0) {
        const auto& [name, field] = fidelity_fields[differs];
        why = name + std::string(" ") + num(r.fidelity.*field, "%.6g") + " differs from its controller's, " +
              num(measured.*field, "%.6g");
    }
    r.fidelity = measured;
    if (why.empty()) return true;
    res.warnings.push_back("explore: candidate " + r.candidate.name + ": its recorded " + why +
                           "; that cache entry is not trusted (replaced by the measurement)");
    for (const auto& [name, field] : size_fields)
        if (field != &CandidateResult::estimate) r.*field = generated.*field;
    r.tables_over_budget = r.flash > opt.flash_budget;
    if (!opt.cache_dir.empty())
        store_cached(cache_path(opt, input_key(problem, res.reference_loops.scripts), r.candidate.name),
                     r.candidate.name, r);
    const int before = res.chosen;
    choose(res);
    return res.chosen == before;
}

CraneProblem chosen_problem(const LoadedProblem& problem, const ExploreResult& res, std::string& description) {
    if (res.chosen < 0)
        throw NumericalError("explore: no candidate fits " + std::to_string(res.flash_budget) + " bytes");
    const CandidateResult& r = res.candidates[static_cast<std::size_t>(res.chosen)];
    description = "Generated by empcc explore from " + std::filesystem::path(problem.path).filename().string() +
                  " (candidate " + r.candidate.name + "): " + r.description + ".";
    return apply_candidate(problem.crane, r.candidate, res.envelope);
}

std::string explore_markdown(const ExploreResult& res) {
    std::ostringstream o;
    const Fidelity& f = res.reference;
    o << "Reference: the full formulation of " << markdown_text(res.source) << ", online MPC: overshoot "
      << num(f.overshoot) << " m, steady-state shortfall " << num(100 * f.steady_shortfall)
      << " % of alpha, residual sway " << num(f.residual_sway) << " rad, time to 95 % " << num(f.t95)
      << " s, limits exceeded by " << num(f.force_excess) << " N and " << num(f.velocity_excess)
      << " m/s (model errors and the nonlinear plant between samples).\n\n";
    o << "| reference run | max overshoot [m] | residual sway [rad] | max abs u [N] | max abs cart velocity [m/s] |\n"
      << "|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < res.reference_runs.size(); ++i) {
        const RunMetrics& m = res.reference_runs[i];
        o << "| " << markdown_text(res.run_names[i]) << " | " << num(m.largest_travel()) << " | "
          << num(m.residual_sway) << " | " << num(m.max_abs_u) << " | " << num(m.max_abs_xdot) << " |\n";
    }
    o << "\n";
    o << "| candidate | status | estimate | regions | laws | nodes | depth | flash: tables + code (tables) [B] | "
         "overshoot gap [m] | "
         "max / rms du [N] | residual sway [rad] | limit excess beyond the full MPC's [N / m/s] | deciding bound | "
         "time [s] | note |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < res.candidates.size(); ++i) {
        const CandidateResult& r = res.candidates[i];
        const bool g = r.status == CandidateStatus::Generated;
        const bool chosen = static_cast<int>(i) == res.chosen;
        o << "| " << markdown_text(r.candidate.name)
          << (chosen ? (res.chosen_fits ? " **(chosen)**" : " **(chosen, outside the fit)**") : "") << " | "
          << status_name(r.status) << " | " << r.estimate << " | " << (g ? std::to_string(r.regions) : "") << " | "
          << (g ? std::to_string(r.laws) : "") << " | " << (g ? std::to_string(r.nodes) : "") << " | "
          << (g ? std::to_string(r.depth) : "") << " | "
          << (g ? std::to_string(r.flash) + " (" + std::to_string(r.tables) + ")" : "") << " | "
          << (r.has_fidelity ? num(r.fidelity.overshoot_gap) : "") << " | "
          << (r.has_fidelity ? num(r.fidelity.du_max) + " / " + num(r.fidelity.du_rms) : "") << " | "
          << (r.has_fidelity ? num(r.fidelity.residual_sway) : "") << " | "
          << (r.has_fidelity ? num(r.fidelity.force_excess_gap) + " / " + num(r.fidelity.velocity_excess_gap) : "")
          << " | " << (r.has_fidelity ? markdown_text(deciding_bound(candidate_bounds(res, r)).describe()) : "")
          << " | " << num(r.seconds, "%.1f") << " | " << markdown_text(r.note) << " |\n";
    }
    return o.str();
}

std::string explore_csv(const ExploreResult& res) {
    std::ostringstream o;
    o << "candidate,status,estimate,regions,merged,laws,nodes,depth,flash,overshoot_gap,du_max,du_rms,residual_sway,"
         "force_excess,velocity_excess,force_excess_gap,velocity_excess_gap,deciding_bound,deciding_ratio,tables,"
         "seconds,chosen\n";
    for (std::size_t i = 0; i < res.candidates.size(); ++i) {
        const CandidateResult& r = res.candidates[i];
        const Fidelity& f = r.fidelity;
        o << csv_field(r.candidate.name) << "," << csv_field(status_name(r.status)) << "," << r.estimate << ","
          << r.regions << "," << r.merged << "," << r.laws << "," << r.nodes << "," << r.depth << "," << r.flash << ","
          << (r.has_fidelity ? num(f.overshoot_gap, "%.6g") : "") << ","
          << (r.has_fidelity ? num(f.du_max, "%.6g") : "") << "," << (r.has_fidelity ? num(f.du_rms, "%.6g") : "")
          << "," << (r.has_fidelity ? num(f.residual_sway, "%.6g") : "") << ","
          << (r.has_fidelity ? num(f.force_excess, "%.6g") : "") << ","
          << (r.has_fidelity ? num(f.velocity_excess, "%.6g") : "") << ","
          << (r.has_fidelity ? num(f.force_excess_gap, "%.6g") : "") << ","
          << (r.has_fidelity ? num(f.velocity_excess_gap, "%.6g") : "") << ","
          << (r.has_fidelity ? csv_field(deciding_bound(candidate_bounds(res, r)).name) : "") << ","
          << (r.has_fidelity ? num(deciding_bound(candidate_bounds(res, r)).ratio(), "%.4g") : "") << "," << r.tables
          << "," << num(r.seconds, "%.2f") << "," << (static_cast<int>(i) == res.chosen ? 1 : 0) << "\n";
    }
    return o.str();
}

std::string explore_json(const ExploreResult& res) {
    json cands = json::array();
    for (const CandidateResult& r : res.candidates) {
        json j = result_json(r);
        if (r.has_fidelity) {
            const FitBound d = deciding_bound(candidate_bounds(res, r));
            j["deciding_bound"] = {
                {"name", d.name}, {"run", d.run}, {"value", d.value}, {"bound", d.bound}, {"basis", d.basis}};
        }
        cands.push_back(j);
    }
    return dump_json(json{{"source", res.source},
                          {"flash_budget", res.flash_budget},
                          {"target", target_name(res.target)},
                          {"chosen_fits", res.chosen_fits},
                          {"reference", fidelity_json(res.reference)},
                          {"chosen", res.chosen < 0
                                         ? json(nullptr)
                                         : json(res.candidates[static_cast<std::size_t>(res.chosen)].candidate.name)},
                          {"candidates", cands}},
                     1) +
           "\n";
}

bool explore_plot(const ExploreResult& res, const std::string& png) {
    std::vector<std::tuple<double, double, std::string>> pts;
    for (const CandidateResult& r : res.candidates)
        if (r.status == CandidateStatus::Generated && r.has_fidelity)
            pts.emplace_back(static_cast<double>(r.flash), r.fidelity.overshoot_gap, r.candidate.name);
    if (pts.empty()) return false;
    // gnuplot's inputs, in temporaries next to the PNG (removed with these objects)
    AtomicFile data_file(png + ".dat"), front_file(png + ".front.dat");
    const std::string data = data_file.temp_path(), front = front_file.temp_path();
    const std::string data_q = gnuplot_file(data), front_q = gnuplot_file(front);
    {
        std::ostream& d = data_file.out();
        for (const auto& [flash, gap, name] : pts) d << flash << " " << gap << " " << name << "\n";
        d.flush();
    }
    std::sort(pts.begin(), pts.end());
    {
        std::ostream& f = front_file.out();
        double best = 1e300;
        for (const auto& [flash, gap, name] : pts)
            if (gap < best) {
                f << flash << " " << gap << " " << name << "\n";
                best = gap;
            }
        f.flush();
    }
    // A single point (the file's own formulation fits) would leave gnuplot an empty range.
    std::string ranges;
    if (pts.size() == 1) {
        const double flash = std::get<0>(pts[0]), gap = std::get<1>(pts[0]);
        char b[128];
        std::snprintf(b, sizeof b, "set xrange [%g:%g]\nset yrange [0:%g]\n", flash / 2, flash * 2, 2 * gap + 1e-3);
        ranges = b;
    }
    const std::string cmd = ranges + "set logscale x\nset xlabel 'flash, " + std::string(real_name(res.real)) +
                            " tables and code on " + target_name(res.target) +
                            " [bytes]'\n"
                            "set ylabel 'overshoot gap to the full MPC [m]'\nset grid\nset key above horizontal\n"
                            "set arrow from " +
                            std::to_string(res.flash_budget) + ", graph 0 to " + std::to_string(res.flash_budget) +
                            ", graph 1 nohead dt 2 lc rgb 'red'\n"
                            "plot " +
                            data_q + " using 1:2 with points pt 7 title 'candidates', " + front_q +
                            " using 1:2 with steps lw 2 title 'Pareto front', " + front_q +
                            " using 1:2:3 with labels offset 0,1 font ',9' notitle\n";
    run_gnuplot(cmd, png, 900, 600);
    return true;
}

}  // namespace empcc
