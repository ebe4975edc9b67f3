#include "crane/kept_fields.hpp"

#include <cstdio>

namespace empcc {

std::vector<std::string> kept_fields_differing(const CraneProblem& full, const CraneProblem& reduced) {
    std::vector<std::string> out;
    const auto kept = [&out](const char* field, double a, double b) {
        if (a == b) return;
        char line[160];
        std::snprintf(line, sizeof line, "%s = %.17g, the file's %.17g", field, b, a);
        out.push_back(line);
    };
    const CraneParams &f = full.crane, &r = reduced.crane;
    kept("crane.mC", f.mC, r.mC);
    kept("crane.mp", f.mp, r.mp);
    kept("crane.l", f.l, r.l);
    kept("crane.Cc", f.Cc, r.Cc);
    kept("crane.Cp", f.Cp, r.Cp);
    kept("crane.g", f.g, r.g);
    kept("limits.u_min", full.limits.u_min, reduced.limits.u_min);
    kept("limits.u_max", full.limits.u_max, reduced.limits.u_max);
    kept("limits.xdot_min", full.limits.xdot_min, reduced.limits.xdot_min);
    kept("limits.xdot_max", full.limits.xdot_max, reduced.limits.xdot_max);
    kept("mpc.Ts", full.mpc.Ts, reduced.mpc.Ts);
    kept("mpc.p", full.mpc.p, reduced.mpc.p);
    kept("mpc.c", full.mpc.c, reduced.mpc.c);
    kept("mpc.lambda2", full.mpc.lambda2, reduced.mpc.lambda2);
    kept("mpc.lambda_u", full.mpc.lambda_u, reduced.mpc.lambda_u);
    kept("dx_max", full.dx_max, reduced.dx_max);
    if (full.hoist.has_value() != reduced.hoist.has_value())
        out.push_back(std::string("hoist ") + (reduced.hoist ? "present" : "absent") + ", the file's " +
                      (full.hoist ? "present" : "absent"));
    if (full.hoist && reduced.hoist) {
        const HoistSettings &f_h = *full.hoist, &r_h = *reduced.hoist;
        kept("hoist.l_min", f_h.l_min, r_h.l_min);
        kept("hoist.l_max", f_h.l_max, r_h.l_max);
        kept("hoist.v_max", f_h.v_max, r_h.v_max);
        kept("hoist.a_max", f_h.a_max, r_h.a_max);
    }
    return out;
}

}  // namespace empcc
