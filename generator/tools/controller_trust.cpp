#include "tools/controller_trust.hpp"

#include "core/error.hpp"
#include "crane/kept_fields.hpp"

#include <cstdio>
#include <filesystem>

namespace empcc {

NativeController load_controller_of(const std::string& file, const std::string& dir, const std::string& what) {
    NativeController c = NativeController::load(dir);
    const std::string hash = file_hash(file);
    if (c.input_hash() != hash)
        throw InputError(what + ": the controller was generated from another file (input hash " + c.input_hash() +
                         ", " + file + " has " + hash + ")");
    return c;
}

LoadedProblem listed_formulation(const NativeController& c) {
    const std::string& f = c.formulation_file();
    if (f.empty()) throw InputError(c.prefix() + ": the controller lists no reduced formulation");
    const std::string& text = c.files().at(std::filesystem::path(f).filename().string());
    return crane_problem(f, parse_crane_problem(text, f));
}

namespace {

void require_kept(const CraneProblem& full, const std::string& full_name, const LoadedProblem& reduced,
                  const std::string& what) {
    const std::vector<std::string> differ = kept_fields_differing(full, reduced.crane);
    if (!differ.empty())
        throw InputError(what + ": " + reduced.path + " is not a reduced formulation of " + full_name + ": " +
                         differ.front() +
                         " (a reduced formulation keeps the file's model, limits, Ts, horizons, weights, dx_max and "
                         "hoist)");
}

}  // namespace

std::optional<LoadedProblem> controller_formulation(const NativeController& c, const LoadedProblem& full,
                                                    const std::string& what) {
    if (c.formulation_file().empty()) return std::nullopt;
    if (!full.is_crane())
        throw InputError(what + ": the controller solves a reduced formulation of a crane file; " + full.path +
                         " is not one");
    LoadedProblem lp = listed_formulation(c);
    require_kept(full.crane, full.path, lp, what);
    return lp;
}

TrustedController trusted_member(const NativeController& family, std::size_t k, const LoadedProblem& full) {
    NativeController m = family.member(k);
    const double l = *m.rope();
    const std::string what = family.prefix() + " member " + m.prefix();
    if (!full.is_crane() || !full.crane.hoist)
        throw InputError(what + ": a family solves a crane file with a hoist section; " + full.path + " has none");
    if (m.formulation_file().empty())  // the file itself at l_k (as the C's number type holds l_k)
        return TrustedController{std::move(m), crane_problem(full.path, at_rope_length(full.crane, l))};
    LoadedProblem lp = listed_formulation(m);
    // The family's list holds l_k in the C's number type: the formulation's must round to it.
    const double stored =
        m.real_double() ? lp.crane.crane.l : static_cast<double>(static_cast<float>(lp.crane.crane.l));
    if (stored != l) {
        char msg[200];
        std::snprintf(msg, sizeof msg, ": %s has crane.l = %.9g, the family's rope length of this member %.9g",
                      lp.path.c_str(), lp.crane.crane.l, l);
        throw InputError(what + msg);
    }
    char at[80];
    std::snprintf(at, sizeof at, " at crane.l = %.9g", lp.crane.crane.l);
    require_kept(at_rope_length(full.crane, lp.crane.crane.l), full.path + at, lp, what);
    return TrustedController{std::move(m), std::move(lp)};
}

TrustedController load_controller_for(const LoadedProblem& full, const std::string& dir, const std::string& what) {
    const std::string& name = what.empty() ? dir : what;
    NativeController c = load_controller_of(full.path, dir, name);
    std::optional<LoadedProblem> f = controller_formulation(c, full, name);
    return TrustedController{std::move(c), std::move(f)};
}

LoadedProblem TrustedController::generated_from(const LoadedProblem& full) const {
    return formulation ? crane_problem(full.path, formulation->crane) : full;
}

void TrustedController::check_partition_file(const std::string& partition, const std::string& dir) const {
    if (formulation && !partition.empty())
        throw InputError("--partition: " + dir + " solves the reduced formulation " + formulation->path +
                         "; its partition is solved here");
}

}  // namespace empcc
