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
#include <optional>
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
// The files of a controller family's directory (family/family_emit.hpp): the family's <prefix>_mpc.h,
// _mpc_config.h, _mpc.c, empcc_pwa.h, example_main.c and CMakeLists.txt, and each member's
// _mpc.h, _mpc_config.h, _mpc.c (and _formulation.json for those in with_formulation).
std::vector<std::string> family_files(const std::string& prefix, const std::vector<std::string>& members,
                                      const std::vector<std::string>& with_formulation);

// A member of a loaded family, as the family's and its own config headers state it.
struct LoadedMember {
    std::string prefix;  // <family prefix>_l<k>
    double l = 0, alpha = 0;  // its rope length and jog step, in the C's number type
    std::string formulation_file, formulation_hash;  // as NativeController's; "" : the file's own
    // Its box as its config header states it (the family's box is their hull), in the C's
    // number type.
    Eigen::VectorXd box_lo, box_hi;
};

class NativeController;

// c compiled to WebAssembly for the browser console (empcc console): the files its manifest
// check read (never the directory again), <prefix>_mpc.c with templates/host_shim.c.in and
// templates/console_shim.c.in, by $EMPCC_WASM_CC (else clang) --target=wasm32 -std=c99 -O2
// -ffp-contract=off -ffreestanding -nostdlib (the host build's arithmetic, no library): the
// module's bytes. A family: its host_family_shim.c.in and every member's <member>_mpc.c. InputError
// naming what when it does not compile, or when the module imports anything or exports other than
// memory, console_io, console_eval and console_alpha (wasm_problem).
std::string wasm_controller(const NativeController& c, const std::string& what);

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
    // A family's directory (its <prefix>_mpc_config.h states the representation "family", the
    // members' are <prefix>_l<k>_mpc_config.h) loads as one controller whose theta has 5
    // entries, the 4 of a member's theta then the rope length:
    //  - the family config is checked first (parse_family_config: the members it names are
    //    exactly <prefix>_l0 ... in order, N from 2 to max_family_members, the rope lengths
    //    increasing, the switch points between them), then the manifest must list exactly
    //    family_files(); each member states the family's input hash and number type, and its
    //    formulation as a controller's;
    //  - each member's <member>_mpc.c is compiled on its own (its object defines
    //    <member>_mpc_eval only), the family's <prefix>_mpc.c with
    //    templates/host_family_shim.c.in (<prefix>_mpc_eval, <prefix>_mpc_alpha and the
    //    adapter's, no undefined symbol but the members' <member>_mpc_eval), all linked with the
    //    runner as above.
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
    // generate --tables ("tree", "lattice" or "auto") and --max-operations as the header states
    // them (a family's members: "tree", 0).
    const std::string& tables() const { return tables_; }
    std::size_t max_operations() const { return max_operations_; }
    std::size_t choice_budget() const { return choice_budget_; }  // GenerateOptions::flash_budget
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

    // A family (theta's last entry the rope length), its members in the order of their rope
    // lengths, its scheduling ("select" or "blend"; "" for a controller of one rope length).
    bool family() const { return !members_.empty(); }
    const std::vector<LoadedMember>& members() const { return members_; }
    const std::string& scheduling() const { return scheduling_; }
    // The jog step at each rope length (<prefix>_mpc_alpha; a controller of one rope length:
    // alpha() at every length).
    std::vector<double> alpha_at(const std::vector<double>& rope_lengths) const;
    double alpha_at(double rope_length) const { return alpha_at(std::vector<double>{rope_length})[0]; }

    // Member k of a family as the family answers for it: theta of 4 entries, each sent with the
    // rope length l_k appended (the family then evaluates member k alone, bit for bit); the
    // member's prefix, box, formulation and files (its own and empcc_pwa.h), alpha the family's
    // alpha_at(l_k), Ts and the force range the family's. Shares the family's child process.
    NativeController member(std::size_t k) const;
    // A member view sending the rope length l instead: what the family answers at l, judged as
    // this member's answer (outside [l_min, l_max] the family clamps l to an end member's).
    NativeController at_rope(double l) const;
    // The rope length a member view appends to each theta; none for a controller or a family.
    const std::optional<double>& rope() const { return rope_; }

  private:
    static NativeController load_single(const std::string& dir, const std::string& prefix);
    static NativeController load_family(const std::string& dir, const std::string& prefix);
    // The points as the child receives them: theta, then the rope length of a member view.
    std::vector<Eigen::VectorXd> sent(const std::vector<Eigen::VectorXd>& thetas) const;
    // The child started on the linked program, its answers read (InputError naming what).
    void start(const std::string& program, const std::string& what, const std::string& stated_real);

    std::shared_ptr<class ControllerProcess> process_;  // shared by copies; the child ends with the last
    std::string prefix_, input_hash_, formulation_file_, formulation_hash_, real_;
    std::string tables_ = "tree";
    std::size_t max_operations_ = 0, choice_budget_ = 0;
    std::map<std::string, std::string> files_;
    std::vector<LoadedMember> members_;
    std::string scheduling_;
    std::optional<double> rope_;
    int n_theta_ = 0;
    double ts_ = 0, alpha_ = 0, u_min_ = 0, u_max_ = 0, u_safe_ = 0;
    Eigen::VectorXd box_lo_, box_hi_;
};

// The controller in a closed loop: u0 is applied whatever the status (the runtime already
// made it safe: clamped box, U_SAFE, force range); on_status, if given, sees every status.
// Copies c (they share the child process).
Controller in_the_loop(const NativeController& c, std::function<void(int status)> on_status = {});
// The same for a family, the rope length as measured at each call.
RopeController rope_in_the_loop(const NativeController& family, std::function<void(int status)> on_status = {});

}  // namespace empcc
