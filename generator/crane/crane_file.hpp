// The crane parameter file (JSON): the crane of eq. (1)/(2), its limits, the MPC settings and
// the parameter box. Parsing validates every field; a bad file throws InputError naming the
// field path (e.g. "mpc.c") and the offending value.
#pragma once
#include "core/problem.hpp"

#include <optional>
#include <string>
#include <vector>

namespace empcc {

// Physical parameters of eq. (1)/(2).
struct CraneParams {
    double mC = 0;  // cart mass [kg]
    double mp = 0;  // payload mass [kg]
    double l = 0;  // rope length [m]
    double Cc = 0;  // cart viscous friction [N s/m]
    double Cp = 0;  // rope viscous friction [N m s/rad]
    double g = 0;  // gravity [m/s^2]
};

// p with the spec's Table I parameter errors as relative factors (mC x 45/38, mp x 1.2,
// l x 1.3/1.5, Cc x 1.25, Cp x 2; g unchanged; a frictionless Cp gets 0.1 N m s/rad x (l / 1.5)):
// the perturbed plant of section V for any crane.
CraneParams with_table_i_errors(const CraneParams& p);

// The undamped pendulum period of the linear model, 2 pi sqrt(l mC / (g (mC + mp))) [s].
double pendulum_period(const CraneParams& c);

// Hardware limits of (11), (20).
struct Limits {
    double u_min = 0, u_max = 0;  // cart force [N]
    double xdot_min = 0, xdot_max = 0;  // cart velocity [m/s]
};

// What the input does after the control horizon c (steps c..p-1 of the prediction).
enum class Tail { Zero, Hold };

// The values the reference w1 takes: any in the box (dx_max, hence alpha, may change at run
// time), or only the operator's 0 and +-alpha of (19) (then the controller answers every w1 at
// the nearest of them: three problems in the three states instead of one in four).
enum class ReferenceHandling { Continuous, Operator };

struct MpcSettings {
    double Ts = 0;  // sampling time [s]
    int p = 0;  // prediction horizon [steps]
    int c = 0;  // control horizon [steps]
    double lambda2 = 0;  // weight of sway rate, (11)
    double lambda_u = 0;  // weight of force, (11)
    std::vector<int> blocks;  // move blocking: block lengths summing to c (default: c blocks of 1)
    Tail tail = Tail::Zero;
    std::vector<int> velocity_steps;  // 1-based prediction steps carrying the cart-velocity limit
    ReferenceHandling reference = ReferenceHandling::Continuous;
};

// A hoist that changes the rope length: a velocity-controlled drive (crane/hoist.hpp).
struct HoistSettings {
    double l_min = 0, l_max = 0;  // rope-length range [m]; crane.l, the design length, lies in it
    double v_max = 0;  // rope speed limit [m/s]
    double a_max = 0;  // rope acceleration limit [m/s^2]
};

// theta = (cart velocity, sway angle, sway rate, w1).
struct CraneProblem {
    std::string source;  // file name, for messages
    CraneParams crane;
    Limits limits;
    MpcSettings mpc;
    double dx_max = 0;  // allowed stopping overshoot (17), [m]
    ParamBox domain;
    std::optional<HoistSettings> hoist;  // the file's optional "hoist" section
};

// The range of a crane file's number field (named as in messages: "crane.mC", "domain.w1"), or
// nullptr for a field without one. Physically generous, so that no crane is refused, yet
// bounded, so that the models they span stay solvable in double (crane_file.cpp has the reasons).
struct FieldRange {
    const char* field;
    double lo, hi;
    bool open;  // the bound at 0 excluded (a sign: u_max > 0)
    const char* unit;
    const char* why;
};
const FieldRange* field_range(const std::string& field);

CraneProblem load_crane_problem(const std::string& path);
// The crane file with its rope at length l [m]: the model a controller scheduled on the measured
// rope length is designed from (the hoist section, if any, stays).
inline CraneProblem at_rope_length(CraneProblem model, double l) {
    model.crane.l = l;
    return model;
}
CraneProblem parse_crane_problem(const std::string& json_text, const std::string& source);

}  // namespace empcc
