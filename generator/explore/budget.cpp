#include "explore/budget.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/text.hpp"
#include "emit/render.hpp"

namespace empcc {

std::string formulation_file_name(const std::string& prefix) { return prefix + "_formulation.json"; }

namespace {

// Why the smallest generated candidate (by flash) does not do: for the error message.
std::string smallest_generated(const ExploreResult& res) {
    const CandidateResult* best = nullptr;
    for (const CandidateResult& r : res.candidates)
        if (r.status == CandidateStatus::Generated && (!best || r.flash < best->flash)) best = &r;
    if (!best) return "no candidate was generated";
    return "the smallest generated one, " + best->candidate.name + ", takes " + std::to_string(best->flash) + " bytes";
}

// "overshoot gap (...): ...; sway ...": the bounds not kept, each as describe(bound) says.
template <class Describe>
std::string exceeded_bounds(const std::vector<FitBound>& bounds, const Describe& describe) {
    std::string out;
    for (const FitBound& b : bounds)
        if (!b.kept()) out += (out.empty() ? "" : "; ") + describe(b);
    return out;
}

// "jog, jog_back, ...": the scripts of the runs (run names are "plant/script", nominal first).
std::string script_names(const ExploreResult& e) {
    std::string out;
    for (std::size_t i = 0; i < e.run_names.size() / 2; ++i)
        out += (i ? ", " : "") + e.run_names[i].substr(e.run_names[i].find('/') + 1);
    return out;
}

// The bound's description for a C comment (the run's name comes from a scripts file).
std::string in_comment(FitBound b) {
    b.run = c_comment_text(b.run);
    return b.describe();
}

// What the file's own formulation takes, or why it is too large.
std::string own_size(const CandidateResult& own) {
    if (own.status == CandidateStatus::Generated)
        return render_doc("formulation_own_size",
                          {{"BYTES", std::to_string(own.flash)}, {"TABLES", std::to_string(own.tables)}});
    return own.note.empty() ? render_doc("formulation_own_too_large", {})
                            : render_doc("formulation_own_too_large_because", {{"NOTE", own.note}});
}

// Whether the chosen candidate keeps the fit: the deciding bound, or the bounds it exceeds.
std::string fit_line(const ExploreResult& e, const std::vector<FitBound>& bounds) {
    if (e.chosen_fits) return render_doc("formulation_fit", {{"DECIDING", in_comment(deciding_bound(bounds))}});
    return render_doc("formulation_outside_fit", {{"EXCEEDED", exceeded_bounds(bounds, in_comment)}});
}

// Where explore ranked by a family's jog target (ExploreOptions::jog_gap_target): whether the
// chosen one keeps it; "" without a target.
std::string jog_target_phrase(const ExploreResult& e, const CandidateResult& c) {
    if (!(e.jog_gap_target > 0)) return "";
    const bool kept = c.fidelity.jog_gap_nominal <= e.jog_gap_target;
    return render_doc(kept ? "formulation_jog_target" : "formulation_jog_target_missed",
                      {{"TARGET", g3(e.jog_gap_target)}, {"GAP", g3(c.fidelity.jog_gap_nominal)}});
}

// The chosen candidate's closed loop against the full MPC's, as explore measured it.
void closed_loop_values(std::map<std::string, std::string>& v, const ExploreResult& e, const CandidateResult& c) {
    const Fidelity &f = c.fidelity, &full = e.reference;
    v["RUNS"] = std::to_string(e.run_names.size());
    v["SCRIPTS"] = c_comment_text(script_names(e));
    v["OVERSHOOT_GAP"] = g3(f.overshoot_gap);
    v["JOG_GAP_NOMINAL"] = g3(f.jog_gap_nominal);
    v["JOG_GAP_ERRORS"] = g3(f.jog_gap_errors);
    v["SWAY_JOG"] = g3(f.sway_jog);
    v["FULL_SWAY_JOG"] = g3(full.sway_jog);
    v["SWAY_BOUND"] = in_comment(candidate_bounds(e, c)[1]);
    v["DU_MAX"] = g3(f.du_max);
    v["DU_RMS"] = g3(f.du_rms);
    v["RESIDUAL_SWAY"] = g3(f.residual_sway);
    v["FULL_RESIDUAL_SWAY"] = g3(full.residual_sway);
    v["STEADY_SHORTFALL"] = g3(100 * f.steady_shortfall);
    v["FULL_STEADY_SHORTFALL"] = g3(100 * full.steady_shortfall);
    v["FORCE_EXCESS"] = g3(f.force_excess);
    v["VELOCITY_EXCESS"] = g3(f.velocity_excess);
    v["FULL_FORCE_EXCESS"] = g3(full.force_excess);
    v["FULL_VELOCITY_EXCESS"] = g3(full.velocity_excess);
    v["FORCE_EXCESS_GAP"] = g3(f.force_excess_gap);
    v["VELOCITY_EXCESS_GAP"] = g3(f.velocity_excess_gap);
}

// The header's account of the reduced formulation (templates/doc/formulation_reduced.in): what
// differs, where it is written out (file), and its closed loop against the full MPC. emit adds
// the input file's name and the formulation's hash.
DocParagraph formulation_doc(const BudgetedController& b, const std::string& file) {
    const CandidateResult& c = b.chosen();
    const ExploreResult& e = b.exploration;
    DocParagraph doc{"formulation_reduced", {}, true};
    auto& v = doc.values;
    v["CANDIDATE"] = c.candidate.name;
    v["FLASH_BUDGET"] = std::to_string(e.flash_budget);
    v["BUDGET_REAL"] = real_name(e.real);
    v["BUDGET_TARGET"] = target_name(e.target);
    v["OWN_SIZE"] = own_size(e.candidates.front());  // the file's own formulation
    v["FIT"] = fit_line(e, candidate_bounds(e, c));
    v["JOG_TARGET"] = jog_target_phrase(e, c);
    v["DIFFERENCES"] = c.description;
    v["REDUCED_FILE"] = file;
    closed_loop_values(v, e, c);
    return doc;
}

}  // namespace

std::string no_fit_message(const LoadedProblem& problem, const ExploreResult& e) {
    if (e.chosen >= 0 && !e.chosen_fits)
        return "no candidate formulation of " + problem.path + " within " + std::to_string(e.flash_budget) +
               " bytes keeps every bound of the fit to its full MPC; the closest, " +
               e.candidates[static_cast<std::size_t>(e.chosen)].candidate.name + ", exceeds: " +
               exceeded_bounds(candidate_bounds(e, e.candidates[static_cast<std::size_t>(e.chosen)]),
                               [](const FitBound& b) { return b.describe(); });
    return "no candidate formulation of " + problem.path + " fits " + std::to_string(e.flash_budget) +
           " bytes of flash (" + smallest_generated(e) + ")";
}

BudgetedController generate_within_budget(const LoadedProblem& problem, const ExploreOptions& eo,
                                          const GenerateOptions& given, bool strict) {
    GenerateOptions go = given;
    go.flash_budget = eo.flash_budget;  // the representation as the candidates were sized
    BudgetedController b;
    b.exploration = explore(problem, eo);
    if (b.fits() && b.chosen().candidate.as_written()) {  // the file's own: its controller as generate makes it
        b.formulation = problem.crane;
        b.generated = generate_controller(problem, go);
        return b;
    }
    // The chosen candidate's controller is measured before its header is written; should that
    // change the choice (its recorded figures were wrong), the new choice is measured in turn
    // (each candidate once: a measured one agrees with itself).
    for (std::size_t round = 0; b.fits() && round <= b.exploration.candidates.size(); ++round) {
        if (strict && !b.exploration.chosen_fits) return b;
        std::string description;
        b.formulation = chosen_problem(problem, b.exploration, description);
        b.generated = generate_controller(reformulated(problem, b.formulation), go);
        const RunSet& ref = b.exploration.reference_loops;
        // The chosen formulation's MPC online, whose exact explicit solution the tables are
        // (verify checks the compiled controller against it), run here and not read from the
        // cache; as explore measures every candidate, so an honest cache entry agrees exactly.
        const RunSet loops = run_online_mpc(b.formulation, ref.scripts, ref.plants, eo.threads, BoxClamp::Clamp);
        CandidateResult sizes;
        record_sizes(b.generated, sizes);
        if (!settle_chosen(b.exploration, problem, eo, compare_runs(loops, ref), sizes)) continue;
        if (strict && !b.exploration.chosen_fits) return b;
        const std::string name = formulation_file_name(go.prefix);
        const std::string text = crane_file_text(b.formulation, description);
        b.generated.info.formulation = formulation_doc(b, name);
        b.generated.info.formulation_hash = text_hash(text);
        b.generated.info.formulation_file = name;
        EmitOptions emit;
        emit.prefix = go.prefix;
        emit.real = go.real;
        emit.target = go.target;
        b.generated.files = emit_generated(b.generated, emit, &b.generated.bytes);
        b.generated.files.push_back({name, text});
        return b;
    }
    if (b.fits()) throw NumericalError("explore: the choice of a candidate did not settle on measured figures");
    return b;
}

}  // namespace empcc
