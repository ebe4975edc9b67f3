// Problem files: the crane parameter file and the generic mpQP file (JSON).
// Parsing validates every field; a bad file throws InputError naming the field path
// (e.g. "mpc.c") and the offending value. Nothing here touches the model maths.
#pragma once
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace empcc {

// Physical parameters of eq. (1)/(2).
struct CraneParams {
    double mC = 0;  // cart mass [kg]
    double mp = 0;  // payload mass [kg]
    double l = 0;   // rope length [m]
    double Cc = 0;  // cart viscous friction [N s/m]
    double Cp = 0;  // rope viscous friction [N m s/rad]
    double g = 0;   // gravity [m/s^2]
};

// The undamped pendulum period of the linear model, 2 pi sqrt(l mC / (g (mC + mp))) [s].
double pendulum_period(const CraneParams& c);

// Hardware limits of (11), (20).
struct Limits {
    double u_min = 0, u_max = 0;        // cart force [N]
    double xdot_min = 0, xdot_max = 0;  // cart velocity [m/s]
};

// What the input does after the control horizon c (steps c..p-1 of the prediction).
enum class Tail { Zero, Hold };

// The values the reference w1 takes: any in the box (dx_max, hence alpha, may change at run
// time), or only the operator's 0 and +-alpha of (19) (then the controller answers every w1 at
// the nearest of them: three problems in the three states instead of one in four).
enum class ReferenceHandling { Continuous, Operator };

struct MpcSettings {
    double Ts = 0;          // sampling time [s]
    int p = 0;              // prediction horizon [steps]
    int c = 0;              // control horizon [steps]
    double lambda2 = 0;     // weight of sway rate, (11)
    double lambda_u = 0;    // weight of force, (11)
    std::vector<int> blocks;  // move blocking: block lengths summing to c (default: c blocks of 1)
    Tail tail = Tail::Zero;
    std::vector<int> velocity_steps;  // 1-based prediction steps carrying the cart-velocity limit
    ReferenceHandling reference = ReferenceHandling::Continuous;
};

// Axis-aligned box of the parameter theta.
struct ParamBox {
    Eigen::VectorXd lo, hi;
    std::vector<std::string> names;  // one per coordinate
};

// theta = (cart velocity, sway angle, sway rate, w1).
struct CraneProblem {
    std::string source;  // file name, for messages
    CraneParams crane;
    Limits limits;
    MpcSettings mpc;
    double dx_max = 0;  // allowed stopping overshoot (17), [m]
    ParamBox domain;
};

// w1 restricted to a few values (ReferenceHandling::Operator): the controller answers at the nearest
// value, so the slab of the box around each value is one problem in the other parameters.
struct ReferenceLevels {
    int index = -1;              // the coordinate of theta that is w1; -1: continuous
    std::vector<double> values;  // ascending, each inside the box
    bool active() const { return index >= 0; }
    // theta with w1 replaced by the nearest value (ties: the smaller |value|).
    Eigen::VectorXd snap(const Eigen::VectorXd& theta) const;
    // The part [lo, hi] of the box's w1 range answered by value i (between the midpoints).
    std::pair<double, double> slab(std::size_t i, const ParamBox& box) const;
};

// Generic mpQP: min 1/2 U'HU + (f + F theta)'U  s.t.  A U <= b + S theta, theta in box.
struct MpQP {
    Eigen::MatrixXd H;
    Eigen::VectorXd f;
    Eigen::MatrixXd F;
    Eigen::MatrixXd A;
    Eigen::VectorXd b;
    Eigen::MatrixXd S;
    ParamBox theta_box;
    std::vector<std::string> row_names;  // one per row of A, for reports
    int n_vars() const { return static_cast<int>(H.rows()); }
    int n_rows() const { return static_cast<int>(A.rows()); }
    int n_params() const { return static_cast<int>(F.cols()); }
};

// The range of a crane file's number field (named as in messages: "crane.mC", "domain.w1"), or
// nullptr for a field without one. Physically generous, so that no crane is refused, yet
// bounded, so that the models they span stay solvable in double (problem.cpp has the reasons).
struct FieldRange {
    const char* field;
    double lo, hi;
    bool open;  // the bound at 0 excluded (a sign: u_max > 0)
    const char* unit;
    const char* why;
};
const FieldRange* field_range(const std::string& field);

// The largest magnitude of a QP's (and a partition's) entries: products of two stay finite,
// which the exact arithmetic's conversions need.
constexpr double max_solvable_entry = 1e150;

// InputError naming the matrix unless qp is one the solvers can honour: every entry finite and
// at most max_solvable_entry in magnitude (products of two stay finite, which the exact arithmetic's
// conversions need), H positive definite with a condition number of at most 1e12 (the double
// QPs keep 4 of their 16 digits). what: the file, hessian_field: what sets H, for the messages.
void check_solvable(const MpQP& qp, const std::string& what, const std::string& hessian_field = "H");

// qp with parameter `index` fixed at `value`: its column of F and S folded into f and b, the
// other parameters (and their box and names) kept in order.
MpQP fix_parameter(const MpQP& qp, int index, double value);

// Why `name` cannot name a parameter, a constraint row or an operator script (theta_names,
// row_names, scripts[i].name): "" if it can. A name is not empty and holds only ASCII letters,
// digits and the few characters that no output treats specially (the message lists them).
std::string name_error(const std::string& name);

enum class ProblemKind { Crane, MpQP };

// Looks at the top-level keys: "crane" -> crane file, "H" -> generic mpQP file.
ProblemKind detect_problem_kind(const std::string& path);

CraneProblem load_crane_problem(const std::string& path);
CraneProblem parse_crane_problem(const std::string& json_text, const std::string& source);

MpQP load_mpqp(const std::string& path);
MpQP parse_mpqp(const std::string& json_text, const std::string& source);

}  // namespace empcc
