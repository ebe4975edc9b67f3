// The simulate command's runs as library calls: the controllers in the loop (online MPC, the
// generated C controller, ZV shaping), the plant, the operator script, and the explicit
// controller's status counts in words. Nothing here writes files or prints.
#pragma once
#include "crane/alpha.hpp"
#include "crane/scenario.hpp"
#include "crane/schedule.hpp"
#include "crane/sim.hpp"
#include "pipeline/pipeline.hpp"
#include "tools/native.hpp"

#include <array>
#include <atomic>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace empcc {

// What a non-zero status bit of the controller means (bit 0 .. 3: ControllerStatus's
// clamped, no region, non-finite, bad table), e.g. "CLAMPED: theta outside the box, ...".
const char* status_name(int bit);

// Counts of the explicit controller's calls and non-zero statuses, shared with its runs.
struct CallCounts {
    std::shared_ptr<std::atomic<long>> flagged = std::make_shared<std::atomic<long>>(0);
    std::shared_ptr<std::atomic<long>> calls = std::make_shared<std::atomic<long>>(0);
    std::shared_ptr<std::array<std::atomic<long>, 4>> by_bit = std::make_shared<std::array<std::atomic<long>, 4>>();

    void count(int status) const;
    // "268 of 1500 calls returned a non-zero status (268 CLAMPED: theta outside the box)".
    std::string describe() const;
};

// The reduced formulation of an explicit controller, with its own alpha.
struct ReducedFormulation {
    LoadedProblem problem;
    double alpha = 0;
};

// The files and choices of a simulation; controllers: a subset of mpc, mpc_fixed, explicit, zv in
// that order, or "all" (resolve_controllers).
struct SimulationInputs {
    std::string file;  // crane file of the controllers
    std::string plant;  // crane file of the simulated plant ("": file)
    std::string events;  // operator script ("": the paper's jog)
    std::vector<std::string> controllers;
    int threads = 2;
};

// Everything but the explicit controller, loaded and checked (InputError for a bad file).
struct SimulationSetup {
    SimulationInputs inputs;
    CraneProblem problem, plant_problem;
    OperatorScript script;
    AlphaResult alpha;  // at the file's rope length
    MpQP qp;  // of file
    // On a hoisting plant (the plant file has a "hoist" section): alpha(l) of file over the hoist's
    // range, the operator's jog step at the measured rope length in every run.
    std::optional<AlphaSchedule> alpha_schedule;
    bool hoisting() const { return plant_problem.hoist.has_value(); }
    bool wants_explicit() const;
};
// The runs on a hoisting plant: mpc is the full online MPC re-formed at the measured rope length
// every sample (the fidelity reference), mpc_fixed the file's MPC frozen at its rope length (and
// its alpha), zv the ZV baseline scheduled on the rope length; the script's hoist events are
// obeyed.
SimulationSetup prepare_simulation(const SimulationInputs& inputs);

// The controllers to run: "all" is every one the plant allows (mpc, explicit, zv on a constant
// rope; mpc, mpc_fixed, zv on a hoisting plant). OptionError for explicit where a file has a hoist
// (the controller family for a range of rope lengths is not generated yet) and for mpc_fixed on a
// constant rope (there it is mpc).
std::vector<std::string> resolve_controllers(const std::vector<std::string>& wanted, const SimulationSetup& setup);

struct Simulation {
    std::optional<NativeController> native;  // with explicit
    std::optional<ReducedFormulation> reduced;
    CallCounts counts;
    // Per online MPC row (mpc, mpc_fixed, mpc_reduced): samples where its QP was infeasible and
    // U_SAFE was applied, as the generated controller does (or_safe).
    std::map<std::string, std::shared_ptr<std::atomic<long>>> infeasible;
    ScenarioPlant plant;
    std::vector<ScenarioRun> runs;
    double seconds = 0;  // of the runs
};

// The explicit controller into sim (native, and reduced with its alpha when the tables solve a
// reduced formulation), refused unless it was generated from the setup's file.
void load_explicit(const SimulationSetup& setup, Simulation& sim, const std::string& explicit_dir,
                   const std::string& what);

// The runs; explicit_dir: the generated controller (with explicit), refused unless it was
// generated from the setup's file (what names it in messages). The online MPC rows solve by
// the KKT-checked dual QP (online_mpc_fast, the same first move to ~1e-9 u_max): the exact QP
// alone takes about 4 minutes per run at c = 50.
Simulation run_simulation(const SimulationSetup& setup, const std::string& explicit_dir, const std::string& what);

}  // namespace empcc
