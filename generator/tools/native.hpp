// A generated C controller, compiled with the host C compiler and loaded into this process,
// so that the simulation and the equivalence checks run the code that ships (tables,
// runtime_c, float rounding), not the partition it came from.
#pragma once
#include "crane/sim.hpp"
#include "empcc_pwa.h"  // runtime_c/: the status bits only (no EMPCC_REAL here)

#include <Eigen/Dense>

#include <functional>
#include <memory>
#include <string>

namespace empcc {

// Status bits of NativeController::eval (<prefix>_mpc_eval): the runtime's.
struct ControllerStatus {
    static constexpr int ok = EMPCC_STATUS_OK, clamped = EMPCC_STATUS_CLAMPED, no_region = EMPCC_STATUS_NO_REGION,
                         nonfinite = EMPCC_STATUS_NONFINITE, bad_table = EMPCC_STATUS_BAD_TABLE;
};

class NativeController {
public:
    // Compiles DIR/<prefix>_mpc.c (the only *_mpc_config.h in DIR names the prefix) with a
    // host adapter into a shared object and loads it. The compiler is $CC, else cc; flags
    // -std=c99 -O2 -ffp-contract=off (what a firmware build would use, minus the target: no
    // fused multiply-add, as the generated header requires). InputError naming
    // DIR when it holds no (or several) controllers, or when compiling or loading fails
    // (the compiler's output is in the message).
    static NativeController load(const std::string& dir);

    // u0 for theta (converted to the controller's number type); returns the status bits of
    // <prefix>_mpc_eval (ControllerStatus). InputError if theta has the wrong size.
    int eval(const Eigen::VectorXd& theta, double& u0) const;
    // theta as the controller receives it: rounded to float, or to its q31 formats (saturated);
    // NaN and Inf unchanged. eval(theta) = eval(received(theta)).
    Eigen::VectorXd received(const Eigen::VectorXd& theta) const;

    const std::string& prefix() const { return prefix_; }
    const std::string& input_hash() const { return input_hash_; }  // FNV-1a 64 in the header
    // The crane file of the reduced formulation the tables solve (empcc generate --flash-budget)
    // and its FNV-1a 64 as the header states it; "" when they solve the input file's own.
    const std::string& formulation_file() const { return formulation_file_; }
    const std::string& formulation_hash() const { return formulation_hash_; }
    const std::string& real() const { return real_; }  // "float", "double" or "q31"
    bool real_double() const { return real_ == "double"; }
    int n_theta() const { return n_theta_; }
    double Ts() const { return ts_; }
    double alpha() const { return alpha_; }
    double u_min() const { return u_min_; }
    double u_max() const { return u_max_; }
    // The box theta is clamped into, as its tables hold it.
    const Eigen::VectorXd& box_lo() const { return box_lo_; }
    const Eigen::VectorXd& box_hi() const { return box_hi_; }

private:
    std::shared_ptr<void> handle_;  // dlclose on the last copy
    int (*eval_)(const double*, double*) = nullptr;
    void (*receive_)(const double*, double*) = nullptr;
    std::string prefix_, input_hash_, formulation_file_, formulation_hash_, real_;
    int n_theta_ = 0;
    double ts_ = 0, alpha_ = 0, u_min_ = 0, u_max_ = 0;
    Eigen::VectorXd box_lo_, box_hi_;
};

// The controller in a closed loop: u0 is applied whatever the status (the runtime already
// made it safe: clamped box, U_SAFE, force range); on_status, if given, sees every status.
// Copies c (they share the loaded object).
Controller in_the_loop(const NativeController& c, std::function<void(int status)> on_status = {});

}  // namespace empcc
