// The generic mpQP and its file (JSON), the parameter box, and the reference levels of a
// parameter. Parsing validates every field; a bad file throws InputError naming the field path
// (e.g. "theta_min[2]") and the offending value. Nothing here knows what the parameters mean.
#pragma once
#include <Eigen/Dense>
#include <string>
#include <vector>

namespace empcc {

// Axis-aligned box of the parameter theta.
struct ParamBox {
    Eigen::VectorXd lo, hi;
    std::vector<std::string> names;  // one per coordinate
};

// One parameter restricted to a few values (a reference the operator only sets to those): the
// controller answers at the nearest value, so the slab of the box around each value is one
// problem in the other parameters.
struct ReferenceLevels {
    int index = -1;  // the coordinate of theta restricted; -1: none (continuous)
    std::vector<double> values;  // ascending, each inside the box
    bool active() const { return index >= 0; }
    // theta with that coordinate replaced by the nearest value (ties: the smaller |value|).
    Eigen::VectorXd snap(const Eigen::VectorXd& theta) const;
    // The part [lo, hi] of the box's range of it answered by value i (between the midpoints).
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

MpQP load_mpqp(const std::string& path);
MpQP parse_mpqp(const std::string& json_text, const std::string& source);

}  // namespace empcc
