// The engine's LPs: the dense dual simplex (lp_dense.cpp), then GLPK's, each answer validated
// by duality; close calls settled at the basis in 50 digits, failures by the exact solver.
#include "numerics/lp.hpp"

#include "core/error.hpp"

#include <glpk.h>

#include <algorithm>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace empcc::lp {

Bounds append(const Bounds& b, double lo, double hi) {
    Bounds out;
    out.lo.resize(b.lo.size() + 1);
    out.hi.resize(b.hi.size() + 1);
    out.lo << b.lo, lo;
    out.hi << b.hi, hi;
    return out;
}

namespace {

// Weak duality with an approximate dual y >= 0: for every feasible x,
// c'x = y'G x + rho'x <= y'w + max over the box of rho'x, with rho = c - G'y; the rounding of
// the sums is charged to the bound (inf if a bound is infinite where rho is not zero).
double dual_bound(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                  const Eigen::VectorXd& c, const Bounds& bounds, const Eigen::VectorXd& y) {
    Eigen::VectorXd rho = c;
    double upper = 0, scale = 0;
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const double yr = y(static_cast<Eigen::Index>(r));
        rho -= yr * G.row(rows[r]).transpose();
        upper += yr * w(rows[r]);
        scale += std::abs(yr * w(rows[r]));
    }
    for (Eigen::Index j = 0; j < rho.size(); ++j)
        if (rho(j) != 0) upper += std::max(rho(j) * bounds.lo(j), rho(j) * bounds.hi(j));
    return upper + 1e-14 * scale;
}

// The answer (x, y, value) is within value_tol of the optimum: x is feasible and the dual
// bound closes the gap.
bool validated(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
               const Eigen::VectorXd& c, const Bounds& bounds, const Eigen::VectorXd& y, const Eigen::VectorXd& x,
               double value) {
    const double tol = value_tol * (1 + std::abs(value));
    for (int row : rows)
        if (w(row) - G.row(row).dot(x) < -tol) return false;  // the point is not feasible
    return dual_bound(G, w, rows, c, bounds, y) - value <= tol;
}

}  // namespace

namespace {

// GLPK keeps an environment per thread (~85 KB) that it never frees by itself: freed when the
// thread ends, or every worker pool (core/parallel.hpp starts one per call) would leak one per
// thread.
struct ThreadEnvironment {
    ~ThreadEnvironment() { glp_free_env(); }
};

// GLPK meets numbers beyond its double arithmetic (a row scaled by 1e200, a crane whose model
// spans 1e300) with an internal assertion: it calls its error hook and abort()s when the hook
// returns. The hook jumps back to guarded_simplex instead, which frees the thread's
// environment, unusable after an error (every GLPK object of the thread with it), so that no
// input can end the process; the caller turns that into a NumericalError. GLPK's messages,
// silent otherwise (msg_lev off), are kept for that error's text.
thread_local std::jmp_buf* glpk_jump = nullptr;
thread_local char glpk_text[240];

extern "C" void glpk_error_hook(void*) { std::longjmp(*glpk_jump, 1); }

extern "C" int glpk_term_hook(void*, const char* s) {
    const std::size_t used = std::strlen(glpk_text);
    std::snprintf(glpk_text + used, sizeof glpk_text - used, "%s", s);
    return 1;  // nothing reaches the terminal
}

// One LP in GLPK's terms: columns with bounds and objective, rows G x <= w, the matrix as
// (ia, ja, ar) from index 1.
struct GlpkLp {
    int d, m;
    const int* col_type;
    const double *col_lo, *col_hi, *c, *w;
    int nonzeros;
    const int *ia, *ja;
    const double* ar;
};

// GLPK's answer: solved (glp_simplex returned 0), its status, x and the row duals, the
// row and column statuses (arrays of d, m entries, filled when optimal).
struct GlpkAnswer {
    bool solved;
    int status;
    double *x, *y;
    int *row_stat, *col_stat;
};

// Every GLPK call of one LP behind the error hook; false if GLPK failed inside (glpk_text says
// how). Only plain data lives in this frame, the one the hook's longjmp returns to.
bool guarded_simplex(const GlpkLp& lp, GlpkAnswer& ans) {
    static thread_local const ThreadEnvironment environment;
    std::jmp_buf jump;
    glpk_jump = &jump;
    glpk_text[0] = '\0';
    if (setjmp(jump) != 0) {
        glp_free_env();
        return false;
    }
    glp_error_hook(glpk_error_hook, nullptr);
    glp_term_hook(glpk_term_hook, nullptr);
    glp_term_out(GLP_ON);  // to the hook only
    glp_prob* p = glp_create_prob();
    glp_set_obj_dir(p, GLP_MAX);
    glp_add_cols(p, lp.d);
    for (int j = 0; j < lp.d; ++j) {
        glp_set_col_bnds(p, j + 1, lp.col_type[j], lp.col_lo[j], lp.col_hi[j]);
        glp_set_obj_coef(p, j + 1, lp.c[j]);
    }
    if (lp.m > 0) glp_add_rows(p, lp.m);
    for (int r = 0; r < lp.m; ++r) glp_set_row_bnds(p, r + 1, GLP_UP, 0, lp.w[r]);
    glp_load_matrix(p, lp.nonzeros, lp.ia, lp.ja, lp.ar);
    glp_smcp parm;
    glp_init_smcp(&parm);
    parm.msg_lev = GLP_MSG_OFF;
    parm.meth = GLP_DUALP;  // primal simplex stalled for minutes on thin slabs
    parm.presolve = GLP_OFF;  // the presolver reported feasible LPs infeasible
    parm.it_lim = 1000;  // these LPs take tens of iterations; more means cycling
    parm.tol_bnd = 1e-10;  // GLPK's default 1e-7 fails validation at value_tol on 3% of LPs
    parm.tol_dj = 1e-10;
    ans.solved = glp_simplex(p, &parm) == 0;
    ans.status = glp_get_status(p);
    if (ans.solved && ans.status == GLP_OPT) {
        for (int j = 0; j < lp.d; ++j) {
            ans.x[j] = glp_get_col_prim(p, j + 1);
            ans.col_stat[j] = glp_get_col_stat(p, j + 1);
        }
        for (int r = 0; r < lp.m; ++r) {
            ans.y[r] = glp_get_row_dual(p, r + 1);
            ans.row_stat[r] = glp_get_row_stat(p, r + 1);
        }
    }
    glp_delete_prob(p);
    glp_term_out(GLP_OFF);
    glp_term_hook(nullptr, nullptr);
    glp_error_hook(nullptr, nullptr);  // never a jump into this frame once it has returned
    return true;
}

// GLPK's optimum, unchecked: x, and the row duals clamped to >= 0 in y. False if not optimal;
// *empty then tells whether GLPK found the rows infeasible. NumericalError if GLPK fails inside.
bool glpk_optimum(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                  const Eigen::VectorXd& c, const Bounds& bounds, Eigen::VectorXd& x, Eigen::VectorXd& y,
                  Basis* basis = nullptr, bool* empty = nullptr) {
    const int d = static_cast<int>(G.cols()), m = static_cast<int>(rows.size());
    std::vector<int> col_type(static_cast<std::size_t>(d));
    std::vector<double> col_lo(static_cast<std::size_t>(d)), col_hi(static_cast<std::size_t>(d)),
        wr(static_cast<std::size_t>(m));
    for (int j = 0; j < d; ++j) {
        const std::size_t k = static_cast<std::size_t>(j);
        const bool has_lo = std::isfinite(bounds.lo(j)), has_hi = std::isfinite(bounds.hi(j));
        col_type[k] = has_lo && has_hi ? GLP_DB : has_lo ? GLP_LO : has_hi ? GLP_UP : GLP_FR;
        col_lo[k] = has_lo ? bounds.lo(j) : 0;
        col_hi[k] = has_hi ? bounds.hi(j) : 0;
    }
    std::vector<int> ia(1), ja(1);
    std::vector<double> ar(1);
    for (int r = 0; r < m; ++r) {
        wr[static_cast<std::size_t>(r)] = w(rows[r]);
        for (int j = 0; j < d; ++j)
            if (G(rows[r], j) != 0.0) {
                ia.push_back(r + 1);
                ja.push_back(j + 1);
                ar.push_back(G(rows[r], j));
            }
    }
    Eigen::VectorXd xs(d), ys(m);
    std::vector<int> row_stat(static_cast<std::size_t>(m)), col_stat(static_cast<std::size_t>(d));
    const GlpkLp lp{d,
                    m,
                    col_type.data(),
                    col_lo.data(),
                    col_hi.data(),
                    c.data(),
                    wr.data(),
                    static_cast<int>(ia.size()) - 1,
                    ia.data(),
                    ja.data(),
                    ar.data()};
    GlpkAnswer ans{false, 0, xs.data(), ys.data(), row_stat.data(), col_stat.data()};
    if (!guarded_simplex(lp, ans)) {
        std::string text = glpk_text;
        std::replace(text.begin(), text.end(), '\n', ' ');
        while (!text.empty() && text.back() == ' ') text.pop_back();
        throw NumericalError("GLPK failed inside an LP of " + std::to_string(d) + " variables and " +
                             std::to_string(m) + " rows (" + text +
                             "): the problem's numbers are beyond what its double arithmetic solves");
    }
    const bool optimal = ans.solved && ans.status == GLP_OPT;
    if (empty) *empty = ans.solved && ans.status == GLP_NOFEAS;
    if (optimal) {
        x = xs;
        y = ys.cwiseMax(0.0);
        if (basis) {
            for (int r = 0; r < m; ++r)
                if (row_stat[static_cast<std::size_t>(r)] == GLP_NU) basis->rows.push_back(r);
            for (int j = 0; j < d; ++j) {
                const int st = col_stat[static_cast<std::size_t>(j)];
                if (st == GLP_NL) basis->at_lower.push_back(j);
                if (st == GLP_NU) basis->at_upper.push_back(j);
            }
        }
    }
    return optimal;
}

}  // namespace

Result maximize(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                const Eigen::VectorXd& c, const Bounds& bounds) {
    return maximize_near(G, w, rows, c, bounds, 0, 0);  // no threshold: any validated answer
}

namespace {

Result solve(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows, const Eigen::VectorXd& c,
             const Bounds& bounds, double threshold, double close, bool trust_empty) {
    Result res;
    Eigen::VectorXd y;
    Basis basis;
    if (dense_optimum(G, w, rows, c, bounds, res.x, y, basis)) {
        res.value = c.dot(res.x);
        if (validated(G, w, rows, c, bounds, y, res.x, res.value)) {
            if (std::abs(res.value - threshold) >= close) {
                res.status = Status::Optimal;
                return res;
            }
            Result v;
            if (verify_vertex(G, w, rows, c, bounds, basis, v)) return v;
        }
        basis = Basis{};  // an unvalidated dense answer: GLPK's turn before any 50-digit check
    }
    bool empty = false;
    if (glpk_optimum(G, w, rows, c, bounds, res.x, y, &basis, &empty)) {
        res.value = c.dot(res.x);
        if (validated(G, w, rows, c, bounds, y, res.x, res.value) && std::abs(res.value - threshold) >= close) {
            res.status = Status::Optimal;
            return res;
        }
        Result v;
        if (verify_vertex(G, w, rows, c, bounds, basis, v)) return v;
    } else if (empty && trust_empty) {
        res.status = Status::Infeasible;
        return res;
    }
    return maximize_exact(G, w, rows, c, bounds);
}

}  // namespace

Result maximize_near(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                     const Eigen::VectorXd& c, const Bounds& bounds, double threshold, double close) {
    return solve(G, w, rows, c, bounds, threshold, close, false);
}

Result maximize_or_empty(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                         const Eigen::VectorXd& c, const Bounds& bounds) {
    return solve(G, w, rows, c, bounds, 0, 0, true);
}

double upper_bound(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                   const Eigen::VectorXd& c, const Bounds& bounds) {
    double trivial = 0;  // max of c'x over the bounds alone
    for (Eigen::Index j = 0; j < c.size(); ++j) trivial += std::max(c(j) * bounds.lo(j), c(j) * bounds.hi(j));
    Eigen::VectorXd x, y;
    Basis basis;
    double bound = trivial;
    if (dense_optimum(G, w, rows, c, bounds, x, y, basis) || glpk_optimum(G, w, rows, c, bounds, x, y))
        bound = std::min(bound, dual_bound(G, w, rows, c, bounds, y));
    return bound;
}

bool maximizer_guess(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                     const Eigen::VectorXd& c, const Bounds& bounds, Eigen::VectorXd& x) {
    Eigen::VectorXd y;
    return glpk_optimum(G, w, rows, c, bounds, x, y);
}

}  // namespace empcc::lp
