#include "tools/console.hpp"

#include "core/error.hpp"
#include "crane/hoist.hpp"
#include "crane/schedule.hpp"
#include "crane/zv.hpp"
#include "core/text.hpp"
#include "emit/embedded_files.hpp"
#include "tools/controller_dir.hpp"
#include "tools/controller_trust.hpp"
#include "tools/simulate.hpp"

#include <nlohmann/json.hpp>

#include <cstddef>

extern const unsigned char empcc_plant_wasm[];  // targets/wasm/plant.cpp, built and embedded by CMake
extern const std::size_t empcc_plant_wasm_size;

namespace empcc {

namespace {

std::string base64(const std::string& bytes) {
    static const char* const digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((bytes.size() + 2) / 3 * 4);
    for (std::size_t i = 0; i < bytes.size(); i += 3) {
        const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
        unsigned v = 0;
        for (std::size_t k = 0; k < 3; ++k)
            v = v << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
        for (std::size_t k = 0; k < 4; ++k) out += k <= n ? digits[(v >> (18 - 6 * k)) & 63] : '=';
    }
    return out;
}

// The representation the header states (tree, lattice, or a family's "family"), checked: the value
// reaches the page.
std::string representation(const NativeController& c) {
    const std::string r =
        define_string(c.files().at(c.prefix() + "_mpc_config.h"), prefix_guard(c.prefix()) + "_MPC_REPRESENTATION");
    if (r != "tree" && r != "lattice" && !(r == "family" && c.family()))
        throw InputError(c.prefix() + "_mpc_config.h states the representation '" + shown_text(r) +
                         "' (tree or lattice; a family's: family)");
    return r;
}

nlohmann::json crane_json(const CraneParams& p) {
    return {{"mC", p.mC}, {"mp", p.mp}, {"l", p.l}, {"Cc", p.Cc}, {"Cp", p.Cp}, {"g", p.g}};
}

// The controller, the problem that stands for its crane, and the jog steps.
struct ConsoleController {
    std::optional<NativeController> native;
    CraneProblem problem;  // crane, limits, Ts and dx_max of the plant and the ZV ghost
    double alpha = 0, zv_alpha = 0;
    std::string source;  // where problem came from
    // A crane with a hoist (the controller a family): the hoist, and the ZV ghost's alpha(l), the
    // knots simulate's hoisting run interpolates.
    std::optional<HoistSettings> hoist;
    std::optional<AlphaSchedule> schedule;
};

ConsoleController load_console_controller(const ConsoleInputs& in) {
    const std::string what = in.dir;
    ConsoleController cc;
    if (!in.crane_file.empty()) {
        if (!load_problem(in.crane_file).is_crane())
            throw InputError("--crane " + in.crane_file +
                             ": a generic mpQP file; the console drives a crane's controller on the crane");
        // As simulate --controller explicit,zv: the same checks, alphas and ZV design.
        const SimulationSetup setup = prepare_simulation({in.crane_file, "", "", {"explicit", "zv"}, 1});
        Simulation sim;
        load_explicit(setup, sim, in.dir, what);
        cc.native = std::move(sim.native);
        if (setup.hoisting()) {
            cc.hoist = setup.plant_problem.hoist;
            cc.schedule = setup.alpha_schedule;
        }
        cc.problem = setup.problem;
        cc.zv_alpha = setup.alpha.alpha;
        cc.alpha = sim.reduced ? sim.reduced->alpha : setup.alpha.alpha;
        cc.source = in.crane_file;
        return cc;
    }
    cc.native = NativeController::load(in.dir);
    if (cc.native->family())
        throw InputError(what + ": a controller family (a crane with a hoist): give --crane FILE, the file it was "
                                "generated from");
    if (cc.native->formulation_file().empty())
        throw InputError(what + ": the controller solves its input file's own formulation (" +
                         cc.native->input_hash() +
                         ") and the directory holds no crane file: give --crane FILE, the file it was generated from");
    const LoadedProblem lp = listed_formulation(*cc.native);
    cc.problem = lp.crane;
    cc.alpha = cc.zv_alpha = solve_alpha(release_problem(cc.problem), cc.problem.dx_max).alpha;
    cc.source = lp.path;  // DIR/<prefix>_formulation.json
    return cc;
}

}  // namespace

ConsoleSite build_console(const ConsoleInputs& in) {
    ConsoleController cc = load_console_controller(in);
    const NativeController& c = *cc.native;
    if (c.n_theta() != (c.family() ? 5 : 4))
        throw InputError(in.dir + ": theta has " + std::to_string(c.n_theta()) +
                         " entries; the console drives a crane's controller (cart velocity, sway, sway rate, w1, and "
                         "a family's rope length)");
    const CraneProblem& pb = cc.problem;
    const double Ts = pb.mpc.Ts, dt = 1e-3;  // simulate's sub-step (SimSettings)
    const std::string module = wasm_controller(c, in.dir);
    const std::string plant(reinterpret_cast<const char*>(empcc_plant_wasm), empcc_plant_wasm_size);

    const VelocityLoop loop = velocity_loop(pb);
    const ZVShaper z = zv_shaper(closed_loop_sway_mode(pb, loop, Ts));
    nlohmann::json status = nlohmann::json::array();
    for (int b = 0; b < 4; ++b) status.push_back(status_name(b));
    ConsoleSite site;
    site.representation = representation(c);
    const nlohmann::json data = {
        {"version", 1},
        {"prefix", c.prefix()},
        {"real", c.real()},
        {"representation", site.representation},
        {"controller_dir", in.dir},
        {"crane_file", cc.source},
        {"input_hash", c.input_hash()},
        {"Ts", Ts},
        {"dt", dt},
        {"substeps", std::lround(Ts / dt)},
        {"alpha", cc.alpha},
        {"zv_alpha", cc.zv_alpha},
        {"dx_max", pb.dx_max},
        {"limits",
         {{"u_min", pb.limits.u_min}, {"u_max", pb.limits.u_max}, {"xdot_min", pb.limits.xdot_min},
          {"xdot_max", pb.limits.xdot_max}}},
        {"crane", crane_json(pb.crane)},
        {"crane_errors", crane_json(with_table_i_errors(pb.crane))},
        {"zv",
         {{"Cc", loop.Cc}, {"mass", loop.mass}, {"tau", loop.tau}, {"u_min", loop.limits.u_min},
          {"u_max", loop.limits.u_max}, {"xdot_min", loop.limits.xdot_min}, {"xdot_max", loop.limits.xdot_max},
          {"A1", z.A1}, {"A2", z.A2}, {"T2", z.T2}}},
        {"status_names", status},
        {"family", c.family()},
        {"n_theta", c.n_theta()},
        {"row_size", 10},
        {"hoist", cc.hoist ? nlohmann::json{{"l_min", cc.hoist->l_min},
                                            {"l_max", cc.hoist->l_max},
                                            {"v_max", cc.hoist->v_max},
                                            {"a_max", cc.hoist->a_max}}
                           : nlohmann::json(nullptr)},
        {"alpha_schedule", cc.schedule ? nlohmann::json{{"l", cc.schedule->l}, {"alpha", cc.schedule->alpha}}
                                       : nlohmann::json(nullptr)},
        {"controller_wasm", base64(module)},
        {"plant_wasm", base64(plant)},
        {"controller_wasm_bytes", module.size()},
        {"plant_wasm_bytes", plant.size()},
    };
    site.files = {{"index.html", embedded_file("templates/console/index.html")},
                  {"console.js", embedded_file("templates/console/console.js")},
                  {"console.css", embedded_file("templates/console/console.css")},
                  {"console_data.js", "window.EMPCC_CONSOLE = " + data.dump(1, ' ', true) + ";\n"}};
    site.prefix = c.prefix();
    site.real = c.real();
    site.crane_source = cc.source;
    site.alpha = cc.alpha;
    site.zv_alpha = cc.zv_alpha;
    site.hoist = cc.hoist.has_value();
    site.controller_wasm_bytes = module.size();
    site.plant_wasm_bytes = plant.size();
    return site;
}

}  // namespace empcc
