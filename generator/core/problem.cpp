// mpQP files -> validated structs. Every check reports "<source>: <field.path> = <value>: <what
// is wrong>" (core/json_input's field readers).
#include "core/problem.hpp"

#include "core/error.hpp"
#include "core/json_input.hpp"
#include "core/tolerances.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <optional>
#include <utility>

namespace empcc {
namespace {

using nlohmann::json;
using namespace field;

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

MpQP parse_mpqp(const std::string& json_text, const std::string& source) {
    const json root = parse_json(json_text, source);
    const Node top{root, "", source};
    check_object(top,
                 {"description", "H", "f", "F", "A", "b", "S", "theta_min", "theta_max", "theta_names", "row_names"});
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

MpQP load_mpqp(const std::string& path) { return parse_mpqp(read_file(path), path); }

void check_solvable(const MpQP& qp, const std::string& what, const std::string& hessian_field) {
    constexpr double max_entry = max_solvable_entry;
    constexpr double max_condition = Tolerances::max_condition;
    const std::pair<const char*, const Eigen::MatrixXd*> mats[] = {
        {"H", &qp.H}, {"F", &qp.F}, {"A", &qp.A}, {"S", &qp.S}};
    const std::pair<const char*, const Eigen::VectorXd*> vecs[] = {{"f", &qp.f}, {"b", &qp.b}};
    const auto bad = [&](const char* name, double v) {
        char msg[160];
        std::snprintf(msg, sizeof msg,
                      ": the QP's %s has an entry %g: every entry must be finite and at most %g in magnitude", name, v,
                      max_entry);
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
        std::snprintf(msg, sizeof msg,
                      ": the QP Hessian has eigenvalues in [%g, %g]: it must be positive definite with a "
                      "condition number of at most %g",
                      lo, hi, max_condition);
        throw InputError(what + ": " + hessian_field + msg);
    }
}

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
        if (std::abs(w - v) < std::abs(w - best) ||
            (std::abs(w - v) == std::abs(w - best) && std::abs(v) < std::abs(best)))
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
