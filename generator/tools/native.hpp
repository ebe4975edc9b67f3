// A generated C controller, compiled with the host C compiler and run in a sandboxed child
// process, so that the simulation and the equivalence checks run the code that ships (tables,
// runtime_c, float rounding), not the partition it came from, and so that a controller
// directory, which is untrusted input, cannot make empcc run anything else.
#pragma once
#include "crane/sim.hpp"
#include "empcc_pwa.h"  // runtime_c/: the status bits only (no EMPCC_REAL here)

#include <Eigen/Dense>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace empcc {

// Status bits of NativeController::eval (<prefix>_mpc_eval): the runtime's.
struct ControllerStatus {
    static constexpr int ok = EMPCC_STATUS_OK, clamped = EMPCC_STATUS_CLAMPED, no_region = EMPCC_STATUS_NO_REGION,
                         nonfinite = EMPCC_STATUS_NONFINITE, bad_table = EMPCC_STATUS_BAD_TABLE;
};

// The files of a controller directory as generate writes them: `formulation` adds the reduced
// formulation's crane file. The manifest must list exactly these.
std::vector<std::string> controller_files(const std::string& prefix, bool formulation);

class NativeController {
  public:
    // The controller in DIR (the only *_mpc_config.h names the prefix):
    //  - DIR's empcc_manifest.txt must list exactly controller_files() and every file must
    //    match its hash; only those files, copied into a private directory, are compiled;
    //  - DIR/<prefix>_mpc.c with templates/host_shim.c.in is compiled to an object with $CC
    //    (else cc), -std=c99 -O2 -ffp-contract=off (a firmware build's flags minus the target:
    //    no fused multiply-add, as the generated header requires). The object must have no
    //    hold only what the emitted C compiles to (controller_dir.hpp, object_problem): code,
    //    data and their relocations, no global but <prefix>_mpc_eval and the adapter's, no
    //    undefined symbol but memcpy, memset and memmove;
    //  - linked with templates/host_runner.c into a program that runs as a child process under
    //    seccomp (read and write on its socket, exit, the clock) and answers eval requests.
    // InputError naming DIR when any of it fails (the compiler's output is in the message), or
    // later, from eval, when the child stops or does not answer within a time limit.
    static NativeController load(const std::string& dir);

    // u0 for theta (converted to the controller's number type); returns the status bits of
    // <prefix>_mpc_eval (ControllerStatus). InputError if theta has the wrong size.
    int eval(const Eigen::VectorXd& theta, double& u0) const;
    // eval at many points in few round trips: (status, u0) per point.
    std::vector<std::pair<int, double>> eval_many(const std::vector<Eigen::VectorXd>& thetas) const;
    // Times `calls` evaluations cycling over the points inside the child (no round trip
    // counted): mean and largest single call [s].
    std::pair<double, double> time_calls(const std::vector<Eigen::VectorXd>& thetas, long calls) const;

    const std::string& prefix() const { return prefix_; }
    const std::string& input_hash() const { return input_hash_; }  // FNV-1a 64 the config header states
    // The crane file of the reduced formulation the tables solve (empcc generate --flash-budget)
    // and its FNV-1a 64 as the manifest and the header state it; "" when they solve the input
    // file's own.
    const std::string& formulation_file() const { return formulation_file_; }
    const std::string& formulation_hash() const { return formulation_hash_; }
    const std::string& real() const { return real_; }  // "float", "double" or "q31"
    bool real_double() const { return real_ == "double"; }
    int n_theta() const { return n_theta_; }
    double Ts() const { return ts_; }
    double alpha() const { return alpha_; }
    double u_min() const { return u_min_; }
    double u_max() const { return u_max_; }
    double u_safe() const { return u_safe_; }
    // The controller's files as the manifest lists them and as they were compiled (name, bytes).
    const std::map<std::string, std::string>& files() const { return files_; }
    // The box theta is clamped into, as its tables hold it.
    const Eigen::VectorXd& box_lo() const { return box_lo_; }
    const Eigen::VectorXd& box_hi() const { return box_hi_; }

  private:
    std::shared_ptr<class ControllerProcess> process_;  // shared by copies; the child ends with the last
    std::string prefix_, input_hash_, formulation_file_, formulation_hash_, real_;
    std::map<std::string, std::string> files_;
    int n_theta_ = 0;
    double ts_ = 0, alpha_ = 0, u_min_ = 0, u_max_ = 0, u_safe_ = 0;
    Eigen::VectorXd box_lo_, box_hi_;
};

// The controller in a closed loop: u0 is applied whatever the status (the runtime already
// made it safe: clamped box, U_SAFE, force range); on_status, if given, sees every status.
// Copies c (they share the child process).
Controller in_the_loop(const NativeController& c, std::function<void(int status)> on_status = {});

}  // namespace empcc
