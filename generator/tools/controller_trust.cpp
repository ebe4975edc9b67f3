#include "tools/controller_trust.hpp"

#include "core/error.hpp"
#include "crane/kept_fields.hpp"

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

std::optional<LoadedProblem> controller_formulation(const NativeController& c, const LoadedProblem& full,
                                                    const std::string& what) {
    const std::string& f = c.formulation_file();
    if (f.empty()) return std::nullopt;
    if (!full.is_crane())
        throw InputError(what + ": the controller solves a reduced formulation of a crane file; " + full.path +
                         " is not one");
    const std::string& text = c.files().at(std::filesystem::path(f).filename().string());
    LoadedProblem lp = crane_problem(f, parse_crane_problem(text, f));
    const std::vector<std::string> differ = kept_fields_differing(full.crane, lp.crane);
    if (!differ.empty())
        throw InputError(what + ": " + f + " is not a reduced formulation of " + full.path + ": " + differ.front() +
                         " (a reduced formulation keeps the file's model, limits, Ts, horizons, weights and dx_max)");
    return lp;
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
