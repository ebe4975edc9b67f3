// Crane files -> validated structs. Every check reports "<source>: <field.path> = <value>: <what
// is wrong>" (core/json_input's field readers).
#include "crane/crane_file.hpp"

#include "core/error.hpp"
#include "core/json_input.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <optional>
#include <tuple>
#include <utility>

namespace empcc {

CraneParams with_table_i_errors(const CraneParams& p) {
    CraneParams e = p;
    e.mC *= 45.0 / 38.0;
    e.mp *= 1.2;
    e.l *= 1.3 / 1.5;
    e.Cc *= 1.25;
    e.Cp = p.Cp > 0 ? 2 * p.Cp : 0.1 * p.l / 1.5;
    return e;
}
namespace {

using namespace field;

constexpr int max_prediction_horizon = 5000;
// Decision variables of the condensed QP (one per block): its Hessian's eigenvalues (check)
// and the exact reference QP cost O(n^3); at 500 they take seconds, at 5000 more than 10
// minutes, and no explicit controller has more than a few dozen.
constexpr int max_moves = 500;

// Beyond these the discretised model spans more than double's range (mC = 1e300 or Ts = 1e-300
// leave the force an effect of 1e-300, and the LPs fail), and no crane comes near them: each
// range reaches an order of magnitude or more past real ones on both sides, from a 0.1 kg lab
// rig on a 5 cm thread to a 100 t harbour crane on 200 m of rope.
constexpr FieldRange field_ranges[] = {
    {"crane.mC", 1e-2, 1e6, false, "kg", "10 g to 1000 t of cart"},
    {"crane.mp", 1e-3, 1e6, false, "kg", "1 g to 1000 t of payload"},
    {"crane.l", 1e-2, 1e3, false, "m", "ropes from 1 cm to 1 km"},
    {"crane.Cc", 0, 1e8, false, "N s/m", "friction forces of at most 1e8 N at 1 m/s"},
    {"crane.Cp", 0, 1e8, false, "N m s/rad", "friction torques of at most 1e8 N m at 1 rad/s"},
    {"crane.g", 0.1, 100, false, "m/s^2", "from a small moon to beyond Jupiter"},
    {"limits.u_min", -1e8, 0, true, "N",
     "a drive of at most 1e8 N (10,000 t at 1 g), and the cart must be able to brake: u_min < 0"},
    {"limits.u_max", 0, 1e8, true, "N",
     "a drive of at most 1e8 N (10,000 t at 1 g), and the cart must be able to drive: u_max > 0"},
    {"limits.xdot_min", -100, 0, true, "m/s",
     "at most 100 m/s, and the cart must be able to move backward: xdot_min < 0"},
    {"limits.xdot_max", 0, 100, true, "m/s",
     "at most 100 m/s, and the cart must be able to move forward: xdot_max > 0"},
    {"mpc.Ts", 1e-4, 10, false, "s", "from 10 kHz control to one move per 10 s"},
    // The alpha search locates the overshoot to 1e-12 m (alpha.cpp, root_tol): from 1 um on, the
    // overshoot at alpha is dx_max to 1e-6 of it.
    {"dx_max", 1e-6, 1e4, false, "m",
     "1 um, far below any crane's positioning, is what the alpha search resolves to 1e-6"},
    {"domain.cart_velocity", -100, 100, false, "m/s", "as the velocity limits"},
    {"domain.sway_angle", -1.5, 1.5, false, "rad", "a rope near horizontal is no pendulum"},
    {"domain.sway_rate", -100, 100, false, "rad/s", "16 turns a second"},
    {"domain.w1", -100, 100, false, "m/s", "as the velocity limits"},
    {"hoist.l_min", 1e-2, 1e3, false, "m", "as crane.l"},
    {"hoist.l_max", 1e-2, 1e3, false, "m", "as crane.l"},
    {"hoist.v_max", 1e-4, 100, false, "m/s", "0.1 mm/s to 100 m/s, five times the fastest mine hoist"},
    {"hoist.a_max", 1e-4, 100, false, "m/s^2", "0.1 mm/s^2 to 10 g"},
};

// The field's range, if it has one (an open bound at 0 excluded).
void check_range(const Node& n, const std::string& field, double v) {
    const FieldRange* r = field_range(field);
    if (!r) return;
    const bool open_lo = r->open && r->lo == 0, open_hi = r->open && r->hi == 0;
    if ((open_lo ? v > r->lo : v >= r->lo) && (open_hi ? v < r->hi : v <= r->hi)) return;
    const auto g = [](double x) {
        char b[32];
        std::snprintf(b, sizeof b, "%g", x);
        return std::string(b);
    };
    const std::string lo = g(r->lo) + (open_lo ? " < " : " <= "), hi = (open_hi ? " < " : " <= ") + g(r->hi);
    n.fail("must satisfy " + lo + field.substr(field.rfind('.') + 1) + hi + " " + r->unit + " (" + r->why + ")");
}

enum class Sign { Any, Positive, NonNegative };

// The one reader behind every scalar field of the crane file.
double required_number(const Node& obj, const std::string& key, Sign sign = Sign::Any) {
    const Node n = required(obj, key);
    const double v = number(n);
    if (sign == Sign::Positive && !(v > 0)) n.fail("must be > 0");
    if (sign == Sign::NonNegative && !(v >= 0)) n.fail("must be >= 0");
    check_range(n, n.path, v);
    return v;
}

int required_int_in(const Node& obj, const std::string& key, int lo, int hi, const std::string& rule) {
    const Node n = required(obj, key);
    const int v = integer(n);
    if (v < lo || v > hi) n.fail("must satisfy " + rule);
    return v;
}

CraneParams parse_crane(const Node& n) {
    check_object(n, {"mC", "mp", "l", "Cc", "Cp", "g"});
    CraneParams c;
    c.mC = required_number(n, "mC", Sign::Positive);
    c.mp = required_number(n, "mp", Sign::Positive);
    c.l = required_number(n, "l", Sign::Positive);
    c.Cc = required_number(n, "Cc", Sign::NonNegative);
    c.Cp = required_number(n, "Cp", Sign::NonNegative);
    c.g = required_number(n, "g", Sign::Positive);
    return c;
}

Limits parse_limits(const Node& n) {
    check_object(n, {"u_min", "u_max", "xdot_min", "xdot_max"});
    Limits l;
    // read unranged: min < max is the first thing to say of a pair
    l.u_min = number(required(n, "u_min"));
    l.u_max = number(required(n, "u_max"));
    l.xdot_min = number(required(n, "xdot_min"));
    l.xdot_max = number(required(n, "xdot_max"));
    check_less(n, "u_min", l.u_min, "u_max", l.u_max);
    check_less(n, "xdot_min", l.xdot_min, "xdot_max", l.xdot_max);
    for (const char* key : {"u_min", "u_max", "xdot_min", "xdot_max"}) {  // the signs after min < max
        const Node k = required(n, key);
        check_range(k, k.path, number(k));
    }
    return l;
}

std::vector<int> parse_blocks(const std::optional<Node>& n, int c) {
    if (!n) return std::vector<int>(static_cast<std::size_t>(c), 1);
    const std::vector<int> blocks = nonempty_int_array(*n);
    long long sum = 0;  // many large blocks could overflow int
    for (std::size_t i = 0; i < blocks.size(); ++i) {
        if (blocks[i] < 1) element(*n, i).fail("must be >= 1");
        sum += blocks[i];
    }
    if (sum != c) n->fail("block lengths sum to " + std::to_string(sum) + ", but must sum to c = " + std::to_string(c));
    return blocks;
}

std::vector<int> parse_velocity_steps(const std::optional<Node>& n, int p) {
    std::vector<int> steps;
    if (!n) {
        for (int k = 1; k <= p; ++k) steps.push_back(k);
        return steps;
    }
    steps = nonempty_int_array(*n);
    for (std::size_t i = 0; i < steps.size(); ++i) {
        if (steps[i] < 1 || steps[i] > p)
            element(*n, i).fail("must satisfy 1 <= step <= p (p = " + std::to_string(p) + ")");
        if (i > 0 && steps[i] <= steps[i - 1])
            element(*n, i).fail("must be > the previous entry (" + std::to_string(steps[i - 1]) + ")");
    }
    return steps;
}

Tail parse_tail(const std::optional<Node>& n) {
    if (!n) return Tail::Zero;
    const std::string t = text(*n);
    if (t == "zero") return Tail::Zero;
    if (t == "hold") return Tail::Hold;
    n->fail("must be \"zero\" or \"hold\"");
}

ReferenceHandling parse_reference(const std::optional<Node>& n) {
    if (!n) return ReferenceHandling::Continuous;
    const std::string t = text(*n);
    if (t == "continuous") return ReferenceHandling::Continuous;
    if (t == "operator") return ReferenceHandling::Operator;
    n->fail("must be \"continuous\" or \"operator\"");
}

MpcSettings parse_mpc(const Node& n) {
    check_object(n, {"Ts", "p", "c", "lambda2", "lambda_u", "blocks", "tail", "velocity_steps", "reference"});
    MpcSettings m;
    m.Ts = required_number(n, "Ts", Sign::Positive);
    m.p = required_int_in(n, "p", 1, max_prediction_horizon, "1 <= p <= " + std::to_string(max_prediction_horizon));
    m.c = required_int_in(n, "c", 1, m.p, "1 <= c <= p (p = " + std::to_string(m.p) + ")");
    m.lambda2 = required_number(n, "lambda2", Sign::NonNegative);
    m.lambda_u = required_number(n, "lambda_u", Sign::NonNegative);
    m.blocks = parse_blocks(find(n, "blocks"), m.c);
    if (static_cast<int>(m.blocks.size()) > max_moves)
        (find(n, "blocks") ? *find(n, "blocks") : required(n, "c"))
            .fail(std::to_string(m.blocks.size()) + " moves: at most " + std::to_string(max_moves) +
                  " decision variables (blocks) are supported");
    m.tail = parse_tail(find(n, "tail"));
    m.velocity_steps = parse_velocity_steps(find(n, "velocity_steps"), m.p);
    m.reference = parse_reference(find(n, "reference"));
    return m;
}

std::pair<double, double> parse_interval(const Node& n) {
    if (array_size(n) != 2) n.fail("must be a 2-element array [lo, hi]");
    const double lo = number(element(n, 0)), hi = number(element(n, 1));
    if (!(lo < hi)) n.fail("must satisfy lo < hi");
    check_range(element(n, 0), n.path, lo);
    check_range(element(n, 1), n.path, hi);
    return {lo, hi};
}

ParamBox parse_domain(const std::optional<Node>& n, const Limits& lim) {
    struct Coordinate {
        const char* name;
        double lo, hi;  // default
    };
    const Coordinate coords[] = {{"cart_velocity", lim.xdot_min, lim.xdot_max},
                                 {"sway_angle", -0.3, 0.3},
                                 {"sway_rate", -1.0, 1.0},
                                 {"w1", lim.xdot_min, lim.xdot_max}};
    ParamBox box;
    for (const auto& c : coords) box.names.push_back(c.name);
    if (n) check_object(*n, box.names);
    box.lo.resize(4);
    box.hi.resize(4);
    for (int i = 0; i < 4; ++i) {
        const auto interval = n ? find(*n, coords[i].name) : std::nullopt;
        std::tie(box.lo[i], box.hi[i]) =
            interval ? parse_interval(*interval) : std::make_pair(coords[i].lo, coords[i].hi);
    }
    return box;
}

// The rope-length range holds crane.l (the design length); its shortest rope swings fastest, so
// the sampling must resolve the sway there too.
HoistSettings parse_hoist(const Node& n, const Node& crane, const CraneParams& c, double Ts) {
    check_object(n, {"l_min", "l_max", "v_max", "a_max"});
    HoistSettings h;
    // read unranged: l_min < l_max is the first thing to say of the pair (as the limits)
    h.l_min = number(required(n, "l_min"));
    h.l_max = number(required(n, "l_max"));
    check_less(n, "l_min", h.l_min, "l_max", h.l_max);
    for (const char* key : {"l_min", "l_max"}) {
        const Node k = required(n, key);
        check_range(k, k.path, number(k));
    }
    h.v_max = required_number(n, "v_max", Sign::Positive);
    h.a_max = required_number(n, "a_max", Sign::Positive);
    if (!(c.l >= h.l_min && c.l <= h.l_max))
        required(crane, "l")
            .fail("must lie in the hoist's rope-length range [hoist.l_min, hoist.l_max] = [" + show(h.l_min) + ", " +
                  show(h.l_max) + "] m");
    CraneParams shortest = c;
    shortest.l = h.l_min;
    if (!(Ts < pendulum_period(shortest) / 2))
        required(n, "l_min")
            .fail("the pendulum's natural period at the shortest rope, " + show(pendulum_period(shortest)) +
                  " s, must exceed twice mpc.Ts = " + show(Ts) + " s");
    return h;
}

}  // namespace

const FieldRange* field_range(const std::string& field) {
    for (const FieldRange& r : field_ranges)
        if (field == r.field) return &r;
    return nullptr;
}

CraneProblem parse_crane_problem(const std::string& json_text, const std::string& source) {
    const nlohmann::json root = parse_json(json_text, source);
    const Node top{root, "", source};
    check_object(top, {"description", "crane", "limits", "mpc", "dx_max", "domain", "hoist"});
    if (auto d = find(top, "description")) text(*d);
    CraneProblem p;
    p.source = source;
    p.crane = parse_crane(required(top, "crane"));
    p.limits = parse_limits(required(top, "limits"));
    const Node mpc = required(top, "mpc");
    p.mpc = parse_mpc(mpc);
    // Sampled slower than twice per swing, the MPC cannot see the sway it is to damp (and the
    // alpha search then fails after minutes). Extreme masses or lengths land here too: their
    // period overflows to 0 or NaN.
    const double period = pendulum_period(p.crane);
    if (!(p.mpc.Ts < period / 2)) {
        char value[32];
        std::snprintf(value, sizeof value, "%.6g", period);
        required(mpc, "Ts").fail(std::string("must be shorter than half the pendulum's natural period 2 pi sqrt(l mC / "
                                             "(g (mC + mp))) = ") +
                                 value + " s");
    }
    p.dx_max = required_number(top, "dx_max", Sign::Positive);
    p.domain = parse_domain(find(top, "domain"), p.limits);
    if (const auto h = find(top, "hoist")) p.hoist = parse_hoist(*h, required(top, "crane"), p.crane, p.mpc.Ts);
    return p;
}

CraneProblem load_crane_problem(const std::string& path) { return parse_crane_problem(read_file(path), path); }


double pendulum_period(const CraneParams& c) { return 2 * M_PI / std::sqrt(c.g * (c.mC + c.mp) / (c.l * c.mC)); }

}  // namespace empcc
