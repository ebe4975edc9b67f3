#include "explore/budget.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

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

// "overshoot gap (...): ...; sway ...": the bounds r does not keep.
std::string exceeded_bounds(const ExploreResult& e, const CandidateResult& r) {
    std::string out;
    for (const FitBound& b : candidate_bounds(e, r))
        if (!b.kept()) out += (out.empty() ? "" : "; ") + b.describe();
    return out;
}

// "jog, jog_back, ...": the scripts of the runs (run names are "plant/script", nominal first).
std::string script_names(const ExploreResult& e) {
    std::string out;
    for (std::size_t i = 0; i < e.run_names.size() / 2; ++i)
        out += (i ? ", " : "") + e.run_names[i].substr(e.run_names[i].find('/') + 1);
    return out;
}

// text as C comment lines of at most 100 characters: " * " then words; indent for the
// continuation lines.
std::string comment(const std::string& text, const std::string& first = " * ", const std::string& indent = " * ") {
    std::string out, line = first;
    bool empty = true;  // no word on line yet
    for (std::size_t start = 0; start < text.size();) {
        std::size_t end = text.find(' ', start);
        if (end == std::string::npos) end = text.size();
        const std::string word = text.substr(start, end - start);
        if (!empty && line.size() + word.size() + 1 > 100) {
            out += line + "\n";
            line = indent;
            empty = true;
        }
        line += (empty ? "" : " ") + word;
        empty = false;
        start = end + 1;
    }
    return out + line;
}

// The bound's description for a C comment (the run's name comes from a scripts file).
std::string in_comment(FitBound b) {
    b.run = c_comment_text(b.run);
    return b.describe();
}

// The header's account of the reduced formulation: what differs, where it is written out, and
// its closed loop against the full MPC.
std::string formulation_doc(const LoadedProblem& problem, const BudgetedController& b, const std::string& file,
                            const std::string& text) {
    const CandidateResult& c = b.chosen();
    const ExploreResult& e = b.exploration;
    const Fidelity& f = c.fidelity;
    const std::string input = c_comment_text(std::filesystem::path(problem.path).filename().string());
    const CandidateResult& own = e.candidates.front();  // the file's own formulation
    const std::string own_size = own.status == CandidateStatus::Generated
                                     ? "takes " + std::to_string(own.flash) + " bytes (" + std::to_string(own.tables) + " of tables)"
                                     : std::string("is too large") + (own.note.empty() ? "" : " (" + own.note + ")");
    const std::string bullet = " *   ", more = " *     ";
    const std::vector<FitBound> bounds = candidate_bounds(e, c);
    std::string fit = e.chosen_fits ? "Fit: every bound of empcc's fit to the full MPC is kept (overshoot gap, sway while pressed, "
                                      "force and velocity beyond the full MPC's excess); the deciding one: "
                                    : "OUTSIDE THE FIT: no candidate within the budget keeps every bound of empcc's fit to the full "
                                      "MPC; this is the closest. Bounds exceeded:";
    if (e.chosen_fits) fit += in_comment(deciding_bound(bounds)) + ".";
    else
        for (const FitBound& fb : bounds)
            if (!fb.kept()) fit += " " + in_comment(fb) + ";";
    return comment("Formulation: a reduced one of " + input + " (empcc explore, candidate " + c.candidate.name +
                   "), the closest to its full MPC within " + std::to_string(e.flash_budget) + " bytes of flash (" +
                   real_name(e.real) + " tables and the code on " + target_name(e.target) + "); " + input +
                   "'s own formulation " + own_size + ".") + "\n" +
           comment(fit) + "\n" +
           comment("What differs: " + c.description + ".") + "\n" +
           comment("The tables are the exact explicit solution of that formulation, written out in full in " + file +
                   " (FNV-1a 64: " + text_hash(text) + "); `empcc verify` checks the controller against it and "
                   "reports its closed loop against the full MPC.") + "\n" +
           comment("Closed loop against the full MPC of " + input + " (online, nonlinear crane, " +
                   std::to_string(e.run_names.size()) + " runs: the operator scripts " + c_comment_text(script_names(e)) +
                   " on the nominal plant and on one with parameter errors), measured by empcc explore:") + "\n" +
           comment("overshoot after a release: at most " + g3(f.overshoot_gap) + " m from the full MPC's (paper jog: " +
                   g3(f.jog_gap_nominal) + " m nominal, " + g3(f.jog_gap_errors) + " m with errors)", bullet, more) + "\n" +
           comment("sway while pressed: at most " + g3(f.sway_jog) + " rad (full MPC: " + g3(e.reference.sway_jog) +
                   " rad); nearest its bound: " + in_comment(bounds[1]), bullet, more) + "\n" +
           comment("force: |u - u_full| at most " + g3(f.du_max) + " N, RMS " + g3(f.du_rms) + " N", bullet, more) + "\n" +
           comment("residual sway: at most " + g3(f.residual_sway) + " rad (full MPC: " + g3(e.reference.residual_sway) +
                   " rad)", bullet, more) + "\n" +
           comment("steady state (long run, nominal): payload velocity " + g3(100 * f.steady_shortfall) +
                   " % below alpha (full MPC: " + g3(100 * e.reference.steady_shortfall) + " %; negative: above)",
                   bullet, more) + "\n" +
           comment("limits: force and cart velocity exceeded by at most " + g3(f.force_excess) + " N and " +
                   g3(f.velocity_excess) + " m/s (full MPC: " + g3(e.reference.force_excess) + " N, " +
                   g3(e.reference.velocity_excess) + " m/s; beyond it on the same run: " + g3(f.force_excess_gap) +
                   " N, " + g3(f.velocity_excess_gap) + " m/s)", bullet, more);
}

}  // namespace

std::string no_fit_message(const LoadedProblem& problem, const ExploreResult& e) {
    if (e.chosen >= 0 && !e.chosen_fits)
        return "no candidate formulation of " + problem.path + " within " + std::to_string(e.flash_budget) +
               " bytes keeps every bound of the fit to its full MPC; the closest, " + e.candidates[static_cast<std::size_t>(e.chosen)].candidate.name +
               ", exceeds: " + exceeded_bounds(e, e.candidates[static_cast<std::size_t>(e.chosen)]);
    return "no candidate formulation of " + problem.path + " fits " + std::to_string(e.flash_budget) + " bytes of flash (" +
           smallest_generated(e) + ")";
}

BudgetedController generate_within_budget(const LoadedProblem& problem, const ExploreOptions& eo,
                                          const GenerateOptions& go, bool strict) {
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
        b.generated.info.formulation = formulation_doc(problem, b, name, text);
        b.generated.info.formulation_hash = text_hash(text);
        b.generated.info.formulation_file = name;
        EmitOptions emit;
        emit.prefix = go.prefix;
        emit.real = go.real;
        emit.target = go.target;
        b.generated.files = emit_controller(b.generated.tree, b.generated.merged, b.generated.info, emit, &b.generated.bytes);
        b.generated.files.push_back({name, text});
        return b;
    }
    if (b.fits()) throw NumericalError("explore: the choice of a candidate did not settle on measured figures");
    return b;
}

}  // namespace empcc
