// Problem files -> validated structs. Every check reports
// "<source>: <field.path> = <value>: <what is wrong>", so a user can fix the file
// without reading this code.
#include "core/problem.hpp"

#include "core/error.hpp"
#include "core/json_input.hpp"
#include "core/tolerances.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <optional>
#include <tuple>
#include <utility>

namespace empcc {
namespace {

using nlohmann::json;

constexpr int max_prediction_horizon = 5000;
// Decision variables of the condensed QP (one per block): its Hessian's eigenvalues (check)
// and the exact reference QP cost O(n^3); at 500 they take seconds, at 5000 more than 10
// minutes, and no explicit controller has more than a few dozen.
constexpr int max_moves = 500;

// nlohmann prints doubles in shortest round-trip form; long arrays are cut so that a
// message stays one readable line.
std::string show(const json& v) {
    constexpr std::size_t max_len = 80;
    const std::string s = v.dump();
    return s.size() <= max_len ? s : s.substr(0, max_len - 3) + "...";
}

std::string show(double v) { return show(json(v)); }

// A JSON value plus its position in the file, for error messages.
struct Node {
    const json& value;
    std::string path;  // "" for the top level
    const std::string& source;

    std::string where() const { return source + ": " + (path.empty() ? "(top level)" : path); }
    [[noreturn]] void fail(const std::string& what) const {
        throw InputError(where() + " = " + show(value) + ": " + what);
    }
    std::string child_path(const std::string& key) const { return path.empty() ? key : path + "." + key; }
};

// Rejects anything that is not an object or has a key outside `known`.
void check_object(const Node& n, const std::vector<std::string>& known) {
    if (!n.value.is_object()) n.fail("object expected");
    for (const auto& item : n.value.items())
        if (std::find(known.begin(), known.end(), item.key()) == known.end())
            throw InputError(n.source + ": " + n.child_path(item.key()) + ": unknown field");
}

std::optional<Node> find(const Node& obj, const std::string& key) {
    const auto it = obj.value.find(key);
    if (it == obj.value.end()) return std::nullopt;
    return Node{*it, obj.child_path(key), obj.source};
}

Node required(const Node& obj, const std::string& key) {
    if (auto n = find(obj, key)) return *n;
    throw InputError(obj.source + ": " + obj.child_path(key) + ": missing required field");
}

std::size_t array_size(const Node& n) {
    if (!n.value.is_array()) n.fail("array expected");
    return n.value.size();
}

Node element(const Node& arr, std::size_t i) {
    return Node{arr.value[i], arr.path + "[" + std::to_string(i) + "]", arr.source};
}

// Non-finite values never get here: nlohmann refuses to parse 1e999 (out_of_range.406).
double number(const Node& n) {
    if (!n.value.is_number()) n.fail("number expected");
    return n.value.get<double>();
}

int integer(const Node& n) {
    if (!n.value.is_number_integer()) n.fail("integer expected");
    // nlohmann stores non-negative integers as uint64 and negative ones as int64.
    const bool fits = n.value.is_number_unsigned()
                          ? n.value.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT_MAX)
                          : n.value.get<std::int64_t>() >= INT_MIN && n.value.get<std::int64_t>() <= INT_MAX;
    if (!fits) n.fail("integer out of range");
    return n.value.get<int>();
}

std::string text(const Node& n) {
    if (!n.value.is_string()) n.fail("string expected");
    return n.value.get<std::string>();
}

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
    {"limits.u_min", -1e8, 0, true, "N", "a drive of at most 1e8 N (10,000 t at 1 g), and the cart must be able to brake: u_min < 0"},
    {"limits.u_max", 0, 1e8, true, "N", "a drive of at most 1e8 N (10,000 t at 1 g), and the cart must be able to drive: u_max > 0"},
    {"limits.xdot_min", -100, 0, true, "m/s", "at most 100 m/s, and the cart must be able to move backward: xdot_min < 0"},
    {"limits.xdot_max", 0, 100, true, "m/s", "at most 100 m/s, and the cart must be able to move forward: xdot_max > 0"},
    {"mpc.Ts", 1e-4, 10, false, "s", "from 10 kHz control to one move per 10 s"},
    // The alpha search locates the overshoot to 1e-12 m (alpha.cpp, root_tol): from 1 um on, the
    // overshoot at alpha is dx_max to 1e-6 of it.
    {"dx_max", 1e-6, 1e4, false, "m", "1 um, far below any crane's positioning, is what the alpha search resolves to 1e-6"},
    {"domain.cart_velocity", -100, 100, false, "m/s", "as the velocity limits"},
    {"domain.sway_angle", -1.5, 1.5, false, "rad", "a rope near horizontal is no pendulum"},
    {"domain.sway_rate", -100, 100, false, "rad/s", "16 turns a second"},
    {"domain.w1", -100, 100, false, "m/s", "as the velocity limits"},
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

// Checks obj.lo_key < obj.hi_key, both already read.
void check_less(const Node& obj, const std::string& lo_key, double lo, const std::string& hi_key, double hi) {
    if (lo < hi) return;
    const Node hi_node = required(obj, hi_key);
    required(obj, lo_key).fail("must be < " + hi_node.path + " (= " + show(hi_node.value) + ")");
}

std::vector<int> nonempty_int_array(const Node& n) {
    const std::size_t size = array_size(n);
    if (size == 0) n.fail("must not be empty");
    std::vector<int> v;
    for (std::size_t i = 0; i < size; ++i) v.push_back(integer(element(n, i)));
    return v;
}

// ---- crane file ----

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
    if (sum != c)
        n->fail("block lengths sum to " + std::to_string(sum) + ", but must sum to c = " + std::to_string(c));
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
    m.p = required_int_in(n, "p", 1, max_prediction_horizon,
                          "1 <= p <= " + std::to_string(max_prediction_horizon));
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

// ---- generic mpQP file ----


// A rectangular array of number rows; [] gives a 0 x 0 matrix.
Eigen::MatrixXd parse_matrix(const Node& n) {
    const std::size_t rows = array_size(n);
    const std::size_t cols = rows == 0 ? 0 : array_size(element(n, 0));
    Eigen::MatrixXd m(rows, cols);
    for (std::size_t i = 0; i < rows; ++i) {
        const Node row = element(n, i);
        if (array_size(row) != cols)
            row.fail("row has " + std::to_string(row.value.size()) + " entries, but " + n.path + "[0] has " +
                     std::to_string(cols));
        for (std::size_t j = 0; j < cols; ++j) m(i, j) = number(element(row, j));
    }
    return m;
}

Eigen::VectorXd parse_vector(const Node& n) {
    Eigen::VectorXd v(array_size(n));
    for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = number(element(n, i));
    return v;
}

// `unit` is e.g. "rows"; `meaning` says where the expected size comes from.
void expect_size(const Node& n, Eigen::Index got, Eigen::Index want, const std::string& unit,
                 const std::string& meaning) {
    if (got != want)
        n.fail("has " + std::to_string(got) + " " + unit + ", expected " + meaning + " = " + std::to_string(want));
}

std::string name(const Node& n) {
    const std::string s = text(n);
    if (const std::string why = name_error(s); !why.empty()) n.fail(why);
    return s;
}

std::vector<std::string> parse_names(const std::optional<Node>& n, Eigen::Index count, const std::string& prefix,
                                     const std::string& meaning) {
    std::vector<std::string> names;
    if (!n) {
        for (Eigen::Index i = 0; i < count; ++i) names.push_back(prefix + std::to_string(i));
        return names;
    }
    expect_size(*n, static_cast<Eigen::Index>(array_size(*n)), count, "entries", meaning);
    for (std::size_t i = 0; i < n->value.size(); ++i) names.push_back(name(element(*n, i)));
    return names;
}

Eigen::MatrixXd parse_hessian(const Node& n) {
    Eigen::MatrixXd H = parse_matrix(n);
    if (H.rows() == 0) n.fail("must not be empty (n >= 1)");
    if (H.rows() != H.cols())
        n.fail("must be square, is " + std::to_string(H.rows()) + " x " + std::to_string(H.cols()));
    const double asym = (H - H.transpose()).cwiseAbs().maxCoeff();
    if (asym > Tolerances::symmetry * H.cwiseAbs().maxCoeff())
        n.fail("must be symmetric, max |H - H'| = " + show(asym));
    // Exact symmetry spares every later stage from caring about rounding-level asymmetry.
    return 0.5 * (H + H.transpose());
}

// theta_min/theta_max of length d with theta_min < theta_max everywhere.
ParamBox parse_theta_box(const Node& top, Eigen::Index d) {
    const std::string meaning = "d (columns of F)";
    const Node lo_node = required(top, "theta_min"), hi_node = required(top, "theta_max");
    ParamBox box;
    box.lo = parse_vector(lo_node);
    box.hi = parse_vector(hi_node);
    expect_size(lo_node, box.lo.size(), d, "entries", meaning);
    expect_size(hi_node, box.hi.size(), d, "entries", meaning);
    for (Eigen::Index i = 0; i < d; ++i)
        if (!(box.lo[i] < box.hi[i]))
            element(hi_node, static_cast<std::size_t>(i))
                .fail("must be > theta_min[" + std::to_string(i) + "] = " + show(lo_node.value[i]));
    box.names = parse_names(find(top, "theta_names"), d, "theta", meaning);
    return box;
}

}  // namespace

const FieldRange* field_range(const std::string& field) {
    for (const FieldRange& r : field_ranges)
        if (field == r.field) return &r;
    return nullptr;
}

// Names label C comments, plots and tables: ASCII letters, digits and these, which none of
// them treats specially.
constexpr const char* name_punctuation = " _-+.,;=<>()[]/^@";

std::string name_error(const std::string& name) {
    if (name.empty()) return "must not be empty";
    for (const char c : name)
        if (!(static_cast<unsigned char>(c) < 0x80 && std::isalnum(static_cast<unsigned char>(c))) &&
            std::string(name_punctuation).find(c) == std::string::npos)
            return std::string("a name may hold only ASCII letters, digits and \"") + name_punctuation +
                   "\" (it labels C comments, plots and tables)";
    return "";
}

CraneProblem parse_crane_problem(const std::string& json_text, const std::string& source) {
    const json root = parse_json(json_text, source);
    const Node top{root, "", source};
    check_object(top, {"description", "crane", "limits", "mpc", "dx_max", "domain"});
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
                                             "(g (mC + mp))) = ") + value + " s");
    }
    p.dx_max = required_number(top, "dx_max", Sign::Positive);
    p.domain = parse_domain(find(top, "domain"), p.limits);
    return p;
}

MpQP parse_mpqp(const std::string& json_text, const std::string& source) {
    const json root = parse_json(json_text, source);
    const Node top{root, "", source};
    check_object(top, {"description", "H", "f", "F", "A", "b", "S", "theta_min", "theta_max", "theta_names",
                       "row_names"});
    if (auto d = find(top, "description")) text(*d);
    MpQP q;
    q.H = parse_hessian(required(top, "H"));
    const Eigen::Index n = q.H.rows();
    const std::string n_meaning = "n (size of H)";

    const auto f = find(top, "f");
    q.f = f ? parse_vector(*f) : Eigen::VectorXd::Zero(n);
    if (f) expect_size(*f, q.f.size(), n, "entries", n_meaning);

    const Node F = required(top, "F");
    q.F = parse_matrix(F);
    expect_size(F, q.F.rows(), n, "rows", n_meaning);
    const Eigen::Index d = q.F.cols();
    if (d == 0) F.fail("must have at least one column (d >= 1)");

    const Node A = required(top, "A"), b = required(top, "b"), S = required(top, "S");
    q.A = parse_matrix(A);
    const Eigen::Index m = q.A.rows();
    const std::string m_meaning = "m (rows of A)";
    if (m == 0) q.A.resize(0, n);  // [] carries no column count
    expect_size(A, q.A.cols(), n, "columns", n_meaning);
    q.b = parse_vector(b);
    expect_size(b, q.b.size(), m, "entries", m_meaning);
    q.S = parse_matrix(S);
    expect_size(S, q.S.rows(), m, "rows", m_meaning);
    if (m == 0) q.S.resize(0, d);
    expect_size(S, q.S.cols(), d, "columns", "d (columns of F)");

    q.theta_box = parse_theta_box(top, d);
    q.row_names = parse_names(find(top, "row_names"), m, "row", m_meaning);
    return q;
}

CraneProblem load_crane_problem(const std::string& path) { return parse_crane_problem(read_file(path), path); }

MpQP load_mpqp(const std::string& path) { return parse_mpqp(read_file(path), path); }

ProblemKind detect_problem_kind(const std::string& path) {
    const json root = parse_json(read_file(path), path);
    if (root.is_object() && root.contains("crane")) return ProblemKind::Crane;
    if (root.is_object() && root.contains("H")) return ProblemKind::MpQP;
    throw InputError(path + ": neither a crane file (no \"crane\") nor an mpQP file (no \"H\")");
}

void check_solvable(const MpQP& qp, const std::string& what, const std::string& hessian_field) {
    constexpr double max_entry = max_solvable_entry;
    constexpr double max_condition = Tolerances::max_condition;
    const std::pair<const char*, const Eigen::MatrixXd*> mats[] = {{"H", &qp.H}, {"F", &qp.F}, {"A", &qp.A}, {"S", &qp.S}};
    const std::pair<const char*, const Eigen::VectorXd*> vecs[] = {{"f", &qp.f}, {"b", &qp.b}};
    const auto bad = [&](const char* name, double v) {
        char msg[160];
        std::snprintf(msg, sizeof msg, ": the QP's %s has an entry %g: every entry must be finite and at most %g in magnitude",
                      name, v, max_entry);
        throw InputError(what + msg);
    };
    for (const auto& [name, m] : mats)
        for (Eigen::Index i = 0; i < m->size(); ++i)
            if (!(std::abs(m->data()[i]) <= max_entry)) bad(name, m->data()[i]);
    for (const auto& [name, v] : vecs)
        for (Eigen::Index i = 0; i < v->size(); ++i)
            if (!(std::abs((*v)(i)) <= max_entry)) bad(name, (*v)(i));
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(qp.H, Eigen::EigenvaluesOnly);
    const double lo = es.eigenvalues().minCoeff(), hi = es.eigenvalues().maxCoeff();
    if (es.info() != Eigen::Success || !(lo > 0) || !(hi <= max_condition * lo)) {
        char msg[200];
        std::snprintf(msg, sizeof msg, ": the QP Hessian has eigenvalues in [%g, %g]: it must be positive definite with a "
                      "condition number of at most %g", lo, hi, max_condition);
        throw InputError(what + ": " + hessian_field + msg);
    }
}

double pendulum_period(const CraneParams& c) { return 2 * M_PI / std::sqrt(c.g * (c.mC + c.mp) / (c.l * c.mC)); }

MpQP fix_parameter(const MpQP& qp, int index, double value) {
    const Eigen::Index d = qp.F.cols(), j = index;
    const auto drop = [&](const Eigen::MatrixXd& M) {
        Eigen::MatrixXd out(M.rows(), d - 1);
        out << M.leftCols(j), M.rightCols(d - 1 - j);
        return out;
    };
    const auto drop_entry = [&](const Eigen::VectorXd& v) {
        Eigen::VectorXd out(d - 1);
        out << v.head(j), v.tail(d - 1 - j);
        return out;
    };
    MpQP s = qp;
    s.f = qp.f + qp.F.col(j) * value;
    s.b = qp.b + qp.S.col(j) * value;
    s.F = drop(qp.F);
    s.S = drop(qp.S);
    s.theta_box.lo = drop_entry(qp.theta_box.lo);
    s.theta_box.hi = drop_entry(qp.theta_box.hi);
    if (static_cast<Eigen::Index>(s.theta_box.names.size()) == d)
        s.theta_box.names.erase(s.theta_box.names.begin() + j);
    return s;
}

Eigen::VectorXd ReferenceLevels::snap(const Eigen::VectorXd& theta) const {
    Eigen::VectorXd t = theta;
    if (!active()) return t;
    double& w = t(index);
    double best = values.front();
    for (double v : values)
        if (std::abs(w - v) < std::abs(w - best) || (std::abs(w - v) == std::abs(w - best) && std::abs(v) < std::abs(best)))
            best = v;
    w = best;
    return t;
}

std::pair<double, double> ReferenceLevels::slab(std::size_t i, const ParamBox& box) const {
    const double lo = i == 0 ? box.lo(index) : 0.5 * (values[i - 1] + values[i]);
    const double hi = i + 1 == values.size() ? box.hi(index) : 0.5 * (values[i] + values[i + 1]);
    return {lo, hi};
}

}  // namespace empcc
