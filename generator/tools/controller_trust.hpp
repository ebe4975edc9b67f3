// The trust checks on a controller directory before it is run against a problem file: it was
// generated from that very file (input hash), and a reduced formulation it solves is one of
// that file (the kept fields). verify and simulate load controllers through these.
#pragma once
#include "pipeline/pipeline.hpp"
#include "tools/native.hpp"

#include <optional>
#include <string>

namespace empcc {

// The controller in dir, refused (InputError) unless it was generated from file; what names
// dir in messages.
NativeController load_controller_of(const std::string& file, const std::string& dir, const std::string& what);

// The reduced formulation whose exact solution c's tables are (its manifest lists it and the
// config header states its hash), from the bytes the manifest check read, checked against the
// crane file it claims to reduce (the same model, limits, Ts, horizons, weights and dx_max);
// none when the tables solve the input file's own. InputError naming what otherwise.
std::optional<LoadedProblem> controller_formulation(const NativeController& c, const LoadedProblem& full,
                                                    const std::string& what);

// The reduced formulation c's manifest lists (the bytes its check read), parsed; InputError if it
// lists none or it does not parse. Not checked against any input file (controller_formulation).
LoadedProblem listed_formulation(const NativeController& c);

// A controller with the problem its tables solve.
struct TrustedController {
    NativeController controller;
    // The reduced one, when it is not full's own (a family member's: always, see trusted_member).
    std::optional<LoadedProblem> formulation;
    // The problem the tables solve: the reduced formulation or full.
    const LoadedProblem& solved(const LoadedProblem& full) const { return formulation ? *formulation : full; }
    // What generate was given for these tables: full, or the reduced formulation's crane under
    // full's file name (the header names the input file) - the input to regenerate them from.
    LoadedProblem generated_from(const LoadedProblem& full) const;
    // InputError unless a partition file given for these tables can be theirs: a reduced
    // formulation's partition is solved here, never read (no solve -o writes one).
    void check_partition_file(const std::string& partition, const std::string& dir) const;
};

// Member k of a family as the family answers for it (NativeController::member) with the problem
// its tables solve, always set: its reduced formulation, checked as controller_formulation's
// against the file at the member's rope length (its crane.l must be the family's l_k, to the
// rounding of the C's number type), or the file itself at l_k. InputError naming the member and
// the field otherwise. The family's input hash is load_controller_of's to check.
TrustedController trusted_member(const NativeController& family, std::size_t k, const LoadedProblem& full);

// Both checks; what names the controller in messages (default: dir).
TrustedController load_controller_for(const LoadedProblem& full, const std::string& dir, const std::string& what = "");

}  // namespace empcc
