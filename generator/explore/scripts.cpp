#include "explore/scripts.hpp"

#include <algorithm>
#include <cmath>

namespace empcc {

constexpr double swing_start_sway = 0.05;  // [rad]

std::vector<NamedScript> builtin_scripts(const CraneProblem& pb) {
    const double hold = std::max(15.0, 4 * pendulum_period(pb.crane));
    return {
        {"jog", paper_jog_script()},
        {"jog_back", {{{paper_jog::t_press, -1}, {paper_jog::t_release, 0}}, paper_jog::t_end}},
        {"tap_0.3s", {{{1.0, 1}, {1.3, 0}}, 8.0}},
        {"tap_1s", {{{1.0, 1}, {2.0, 0}}, 9.0}},
        {"reversal", {{{1.0, 1}, {4.0, -1}, {7.0, 0}}, 15.0}},
        {"taps", {{{1.0, 1}, {1.5, 0}, {2.5, 1}, {3.0, 0}, {4.0, 1}, {4.5, 0}}, 11.0}},
        {"long", {{{1.0, 1}, {1.0 + hold, 0}}, 9.0 + hold}},
        // A load picked up 5 % of the rope length off-centre: it swings from the start, and the
        // operator jogs before it has settled.
        {"swing_start",
         [] {
             OperatorScript s = paper_jog_script();
             s.initial_sway = swing_start_sway;
             return s;
         }()},
    };
}

std::vector<NamedPlant> fidelity_plants(const CraneProblem& pb) {
    return {{"nominal", pb.crane}, {"errors", with_table_i_errors(pb.crane)}};
}

}  // namespace empcc
