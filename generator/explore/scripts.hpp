// What every candidate controller is measured on: the operator's button scripts and the
// plants they run on (the nominal crane and one with parameter errors).
#pragma once
#include "crane/scenario.hpp"

#include <string>
#include <vector>

namespace empcc {

// The built-in scripts (NamedScript: crane/scenario.hpp): the paper's jog and its mirror, taps
// of 0.3 s and 1 s, a reversal without a stop (forward 3 s, back 3 s), repeated taps, a long run
// that reaches steady state (held for four pendulum periods, at least 15 s), and the jog of a
// load that starts swinging (0.05 rad: picked up 5 % of the rope length off-centre).
std::vector<NamedScript> builtin_scripts(const CraneProblem& pb);

struct NamedPlant {
    std::string name;  // "nominal", "errors"
    CraneParams crane;
};

// The nominal crane and the crane with the paper's Table I errors (with_table_i_errors).
std::vector<NamedPlant> fidelity_plants(const CraneProblem& pb);

}  // namespace empcc
