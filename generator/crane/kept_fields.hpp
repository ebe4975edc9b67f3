// What a reduced formulation must keep of the crane file it reduces (explore's candidates turn
// only the other knobs; verify and simulate refuse a controller's formulation that differs).
#pragma once
#include "crane/crane_file.hpp"

#include <string>
#include <vector>

namespace empcc {

// What a reduced formulation must keep of the file it reduces (the model, the limits, Ts, the
// horizons, the weights, dx_max and the hoist: only the knobs apply_candidate turns may differ), one line
// per field where reduced differs from full ("limits.u_max = 300, the file's 150").
std::vector<std::string> kept_fields_differing(const CraneProblem& full, const CraneProblem& reduced);

}  // namespace empcc
