#include "crane/alpha.hpp"

#include "core/error.hpp"
#include "crane/model.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpSolveStatistics.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <future>
#include <sstream>

namespace empcc {

namespace {

constexpr double agreement_tol = 1e-6;  // m/s, Ipopt vs bracketing: two independent solvers must agree
constexpr double root_tol = 1e-12;  // m on f, m/s on the bracket width

std::string fmt(double v) {
    std::ostringstream s;
    s.precision(9);
    s << v;
    return s.str();
}

// One evaluation of f(alpha) = max DeltaX(alpha) - dx_max.
struct Sample {
    double alpha, f;
};

Sample sample(const ReleaseProblem& rp, double alpha, double dx_max) {
    return {alpha, predicted_overshoot(rp, alpha).max - dx_max};
}

// The root of f is the largest alpha with f <= 0 only if f is nondecreasing; every value the
// search saw must agree with that (slack: the QP solution is rounded to double).
void check_monotone(std::vector<Sample> seen) {
    std::sort(seen.begin(), seen.end(), [](const Sample& a, const Sample& b) { return a.alpha < b.alpha; });
    for (size_t i = 1; i < seen.size(); ++i)
        if (seen[i].f < seen[i - 1].f - root_tol)
            throw NumericalError("the predicted overshoot decreases from alpha = " + fmt(seen[i - 1].alpha) + " to " +
                                 fmt(seen[i].alpha) + " m/s: (19) may have several roots");
}

// Secant through the two latest iterates (Dekker), bisection when the step leaves the
// bracket (lo, hi) or the bracket failed to halve over the last two steps. f(lo) < 0 < f(hi).
RootSearch bracket_root(const ReleaseProblem& rp, double dx_max, Sample lo, Sample hi) {
    std::vector<Sample> seen{lo, hi};
    std::vector<double> widths;  // of the bracket before each step
    Sample older = lo, latest = hi;
    for (int it = 0; it < 200; ++it) {
        const double width = hi.alpha - lo.alpha;
        const bool slow = widths.size() >= 2 && width > 0.5 * widths[widths.size() - 2];
        widths.push_back(width);
        double a = latest.alpha - latest.f * (latest.alpha - older.alpha) / (latest.f - older.f);
        if (slow || !(a > lo.alpha && a < hi.alpha)) a = 0.5 * (lo.alpha + hi.alpha);
        const Sample s = sample(rp, a, dx_max);
        seen.push_back(s);
        (s.f < 0 ? lo : hi) = s;
        older = latest;
        latest = s;
        const bool converged = std::abs(s.f) <= root_tol;
        if (converged || hi.alpha - lo.alpha <= root_tol) {
            check_monotone(seen);
            const Sample& best = converged ? s : lo;  // lo meets the limit
            return {best.alpha, best.f, static_cast<int>(seen.size())};
        }
    }
    throw NumericalError("bracketing root search for alpha did not converge");
}

// ---- Ipopt ----

// The QP (12) at theta = alpha e1 in units where Ipopt sees numbers of order one: U = sigma v,
// rows of A scaled to unit norm, cost divided by h. The minimiser is the same, the
// multipliers are lambda_hat_i = a_i lambda_i / h.
struct ScaledKKT {
    double sigma = 1, h = 1;
    Eigen::MatrixXd H;  // sigma^2 H / h
    Eigen::VectorXd q0, q1;  // sigma (f, F e1) / h: q(alpha) = q0 + alpha q1
    Eigen::MatrixXd A;  // sigma A_i / a_i
    Eigen::VectorXd r0, r1;  // (b, S e1)_i / a_i: rhs(alpha) = r0 + alpha r1
    Eigen::VectorXd a;  // a_i = |sigma A_i|
    Eigen::VectorXd d1;  // (18): DeltaX = alpha d1 + Gv v, d1 = F0 e2 (x0 = alpha e2)
    Eigen::MatrixXd Gv;  // sigma G0
};

ScaledKKT scale_kkt(const ReleaseProblem& rp, double sigma) {
    const MpQP& qp = rp.qp;
    ScaledKKT k;
    k.sigma = sigma;
    k.h = sigma * sigma * qp.H.cwiseAbs().maxCoeff();
    k.H = sigma * sigma / k.h * qp.H;
    k.q0 = sigma / k.h * qp.f;
    k.q1 = sigma / k.h * qp.F.col(0);
    k.a = (sigma * qp.A).rowwise().norm();
    for (Eigen::Index i = 0; i < k.a.size(); ++i)
        if (k.a(i) == 0.0) k.a(i) = 1.0;  // an empty row stays empty
    k.A = k.a.cwiseInverse().asDiagonal() * (sigma * qp.A);
    k.r0 = qp.b.cwiseQuotient(k.a);
    k.r1 = qp.S.col(0).cwiseQuotient(k.a);
    k.d1 = rp.F0.col(1);
    k.Gv = sigma * rp.G0;
    return k;
}

// Problem (19) as one NLP over z = (alpha, v, lambda, s), lambda >= 0, s >= 0, in the units
// of ScaledKKT:
//   max alpha  s.t.  H v + q(alpha) + A'lambda = 0        (stationarity of (12))
//                    A v + s = rhs(alpha)                  (primal feasibility)
//                    lambda_i s_i <= eps                   (relaxed complementarity)
//                    alpha d1 + Gv v <= dx_max             (overshoot (18))
// Everything is linear except the m bilinear complementarity rows, so the Jacobian has a
// constant sparse part and the Hessian of the Lagrangian m entries.
class ReleaseNLP : public Ipopt::TNLP {
  public:
    using Index = Ipopt::Index;
    using Number = Ipopt::Number;

    ReleaseNLP(const ScaledKKT& k, double xdot_max, double dx_max, Eigen::VectorXd z0)
        : k_(k),
          xdot_max_(xdot_max),
          dx_max_(dx_max),
          n_(static_cast<int>(k.H.rows())),
          m_(static_cast<int>(k.A.rows())),
          p_(static_cast<int>(k.Gv.rows())),
          z_(std::move(z0)) {
        // Constant Jacobian entries, row by row; the complementarity rows come last.
        for (int i = 0; i < n_; ++i) {
            add(i, 0, k.q1(i));
            for (int j = 0; j < n_; ++j) add(i, iv(j), k.H(i, j));
            for (int r = 0; r < m_; ++r) add(i, il(r), k.A(r, i));
        }
        for (int r = 0; r < m_; ++r) {
            add(n_ + r, 0, -k.r1(r));
            for (int j = 0; j < n_; ++j) add(n_ + r, iv(j), k.A(r, j));
            add(n_ + r, is(r), 1.0);
        }
        for (int t = 0; t < p_; ++t) {
            add(n_ + 2 * m_ + t, 0, k.d1(t));
            for (int j = 0; j < n_; ++j) add(n_ + 2 * m_ + t, iv(j), k.Gv(t, j));
        }
    }

    double eps = 1.0;  // read by Ipopt through get_bounds_info at each solve
    const Eigen::VectorXd& z() const { return z_; }
    double complementarity() const {
        return m_ ? (z_.segment(il(0), m_).cwiseProduct(z_.segment(is(0), m_))).maxCoeff() : 0.0;
    }

    bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
        n = n_vars();
        m = n_ + 2 * m_ + p_;
        nnz_jac = static_cast<Index>(val_.size()) + 2 * m_;
        nnz_h = m_;
        style = C_STYLE;
        return true;
    }

    bool get_bounds_info(Index, Number* xl, Number* xu, Index, Number* gl, Number* gu) override {
        constexpr double inf = 1e20;
        std::fill(xl, xl + n_vars(), -inf);
        std::fill(xu, xu + n_vars(), inf);
        xl[0] = 0;
        xu[0] = xdot_max_;
        std::fill(xl + il(0), xl + n_vars(), 0.0);  // lambda >= 0, s >= 0
        for (int i = 0; i < n_; ++i) gl[i] = gu[i] = -k_.q0(i);
        for (int r = 0; r < m_; ++r) gl[n_ + r] = gu[n_ + r] = k_.r0(r);
        for (int r = 0; r < m_; ++r) {
            gl[n_ + m_ + r] = -inf;
            gu[n_ + m_ + r] = eps;
        }
        for (int t = 0; t < p_; ++t) {
            gl[n_ + 2 * m_ + t] = -inf;
            gu[n_ + 2 * m_ + t] = dx_max_;
        }
        return true;
    }

    // The primal point of the previous solve (or the warm start); with warm_start_init_point
    // Ipopt also asks for multipliers, which are those of the previous solve.
    bool get_starting_point(Index, bool init_x, Number* x, bool init_z, Number* zl, Number* zu, Index m,
                            bool init_lambda, Number* lambda) override {
        if (init_x) std::copy(z_.data(), z_.data() + n_vars(), x);
        if (init_z) {
            if (zl_.size() == 0) return false;
            std::copy(zl_.data(), zl_.data() + n_vars(), zl);
            std::copy(zu_.data(), zu_.data() + n_vars(), zu);
        }
        if (init_lambda) {
            if (mult_.size() == 0) return false;
            std::copy(mult_.data(), mult_.data() + m, lambda);
        }
        return true;
    }

    bool eval_f(Index, const Number* x, bool, Number& f) override {
        f = -x[0];
        return true;
    }

    bool eval_grad_f(Index, const Number*, bool, Number* g) override {
        std::fill(g, g + n_vars(), 0.0);
        g[0] = -1.0;
        return true;
    }

    bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
        const double alpha = x[0];
        const Eigen::Map<const Eigen::VectorXd> v(x + iv(0), n_), lam(x + il(0), m_), s(x + is(0), m_);
        Eigen::Map<Eigen::VectorXd>(g, n_) = k_.H * v + alpha * k_.q1 + k_.A.transpose() * lam;
        Eigen::Map<Eigen::VectorXd>(g + n_, m_) = k_.A * v + s - alpha * k_.r1;
        Eigen::Map<Eigen::VectorXd>(g + n_ + m_, m_) = lam.cwiseProduct(s);
        Eigen::Map<Eigen::VectorXd>(g + n_ + 2 * m_, p_) = alpha * k_.d1 + k_.Gv * v;
        return true;
    }

    bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* row, Index* col, Number* val) override {
        const size_t nl = val_.size();
        if (!val) {
            std::copy(row_.begin(), row_.end(), row);
            std::copy(col_.begin(), col_.end(), col);
            for (int r = 0; r < m_; ++r) {  // d(lambda_r s_r) / d(lambda_r, s_r)
                row[nl + 2 * r] = row[nl + 2 * r + 1] = n_ + m_ + r;
                col[nl + 2 * r] = il(r);
                col[nl + 2 * r + 1] = is(r);
            }
            return true;
        }
        std::copy(val_.begin(), val_.end(), val);
        for (int r = 0; r < m_; ++r) {
            val[nl + 2 * r] = x[is(r)];
            val[nl + 2 * r + 1] = x[il(r)];
        }
        return true;
    }

    // Lower triangle of the Lagrangian's Hessian: only mu_r * d2(lambda_r s_r) = mu_r.
    bool eval_h(Index, const Number*, bool, Number, Index, const Number* mu, bool, Index, Index* row, Index* col,
                Number* val) override {
        for (int r = 0; r < m_; ++r) {
            if (!val) {
                row[r] = is(r);
                col[r] = il(r);
            } else {
                val[r] = mu[n_ + m_ + r];
            }
        }
        return true;
    }

    void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number* zl, const Number* zu, Index m,
                           const Number*, const Number* lambda, Number, const Ipopt::IpoptData*,
                           Ipopt::IpoptCalculatedQuantities*) override {
        z_ = Eigen::Map<const Eigen::VectorXd>(x, n);
        zl_ = Eigen::Map<const Eigen::VectorXd>(zl, n);
        zu_ = Eigen::Map<const Eigen::VectorXd>(zu, n);
        mult_ = Eigen::Map<const Eigen::VectorXd>(lambda, m);
    }

  private:
    int n_vars() const { return 1 + n_ + 2 * m_; }
    int iv(int j) const { return 1 + j; }
    int il(int r) const { return 1 + n_ + r; }
    int is(int r) const { return 1 + n_ + m_ + r; }
    void add(int r, int c, double v) {
        if (v == 0.0) return;  // structural zero (e.g. the lower-triangular G3 of E)
        row_.push_back(r);
        col_.push_back(c);
        val_.push_back(v);
    }

    const ScaledKKT& k_;
    double xdot_max_, dx_max_;
    int n_, m_, p_;
    Eigen::VectorXd z_, zl_, zu_, mult_;
    std::vector<Index> row_, col_;
    std::vector<double> val_;
};

std::string status_name(Ipopt::ApplicationReturnStatus s) {
    switch (s) {
        case Ipopt::Solve_Succeeded:
            return "Solve_Succeeded";
        case Ipopt::Solved_To_Acceptable_Level:
            return "Solved_To_Acceptable_Level";
        case Ipopt::Infeasible_Problem_Detected:
            return "Infeasible_Problem_Detected";
        case Ipopt::Search_Direction_Becomes_Too_Small:
            return "Search_Direction_Becomes_Too_Small";
        case Ipopt::Diverging_Iterates:
            return "Diverging_Iterates";
        case Ipopt::Maximum_Iterations_Exceeded:
            return "Maximum_Iterations_Exceeded";
        case Ipopt::Restoration_Failed:
            return "Restoration_Failed";
        case Ipopt::Error_In_Step_Computation:
            return "Error_In_Step_Computation";
        default:
            return "ApplicationReturnStatus " + std::to_string(static_cast<int>(s));
    }
}

// Initial point: the reference QP at alpha0, mapped to scaled units.
Eigen::VectorXd warm_start(const ScaledKKT& k, double alpha0, const QPSolution& s) {
    const Eigen::Index n = s.U.size(), m = s.lambda.size();
    Eigen::VectorXd z(1 + n + 2 * m);
    const Eigen::VectorXd v = s.U / k.sigma;
    z(0) = alpha0;
    z.segment(1, n) = v;
    z.segment(1 + n, m) = k.a.cwiseProduct(s.lambda) / k.h;
    z.segment(1 + n + m, m) = (k.r0 + alpha0 * k.r1 - k.A * v).cwiseMax(0.0);
    return z;
}

}  // namespace

ReleaseProblem release_problem(const CraneQP& qp, const CraneProblem& problem) {
    return {to_mpqp(qp, problem.domain), qp.pred.F[PayloadPosition], qp.pred.G[PayloadPosition],
            problem.limits.xdot_max};
}

ReleaseProblem release_problem(const CraneProblem& problem) {
    return release_problem(build_crane_qp(problem), problem);
}

Eigen::VectorXd release_theta(double alpha) { return Eigen::Vector4d(alpha, 0, 0, 0); }

Overshoot predicted_overshoot(const ReleaseProblem& rp, double alpha) {
    Overshoot o;
    o.alpha = alpha;
    o.U0 = solve_reference_qp(rp.qp, release_theta(alpha));
    o.DeltaX = rp.F0 * Vec4(0, alpha, 0, 0) + rp.G0 * o.U0.U;  // (18)
    Eigen::Index k = 0;
    o.max = o.DeltaX.maxCoeff(&k);
    o.peak_step = static_cast<int>(k) + 1;
    return o;
}

namespace {
// dx_max must lie in its field's range (crane/crane_file.cpp); the limit is active below the
// overshoot at xdot_max.
void check_dx_max(const ReleaseProblem& rp, double dx_max, double reachable) {
    const FieldRange& range = *field_range("dx_max");
    if (dx_max >= range.lo && dx_max <= range.hi) return;
    if (std::isfinite(dx_max) && dx_max > 0)
        throw InputError("dx_max = " + fmt(dx_max) + " m: must satisfy " + fmt(range.lo) +
                         " <= dx_max <= " + fmt(range.hi) + " m (" + range.why + ")");
    throw InputError("dx_max = " + fmt(dx_max) + " m cannot be met: the overshoot reachable with alpha in (0, " +
                     fmt(rp.xdot_max) + "] m/s is (0, " + fmt(reachable) +
                     "] m (larger dx_max give alpha = " + fmt(rp.xdot_max) + ")");
}
}  // namespace

RootSearch alpha_by_bracketing(const ReleaseProblem& rp, double dx_max) {
    const double top = predicted_overshoot(rp, rp.xdot_max).max;
    check_dx_max(rp, dx_max, top);
    const Sample hi{rp.xdot_max, top - dx_max};
    if (hi.f <= 0) return {rp.xdot_max, hi.f, 1};  // the limit is inactive
    return bracket_root(rp, dx_max, sample(rp, 0.0, dx_max), hi);
}

IpoptResult alpha_by_ipopt(const ReleaseProblem& rp, double dx_max) {
    const Overshoot top = predicted_overshoot(rp, rp.xdot_max);
    check_dx_max(rp, dx_max, top.max);
    // Warm start on the chord of f through alpha = 0 (no overshoot) and xdot_max.
    const double alpha0 = rp.xdot_max * std::min(1.0, dx_max / top.max);
    const QPSolution s0 = solve_reference_qp(rp.qp, release_theta(alpha0));
    const ScaledKKT k = scale_kkt(rp, std::max(1.0, s0.U.cwiseAbs().maxCoeff()));

    Ipopt::SmartPtr<ReleaseNLP> nlp = new ReleaseNLP(k, rp.xdot_max, dx_max, warm_start(k, alpha0, s0));
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    Ipopt::OptionsList& opt = *app->Options();
    opt.SetIntegerValue("print_level", 0);
    opt.SetStringValue("sb", "yes");
    opt.SetNumericValue("tol", 1e-12);
    opt.SetNumericValue("constr_viol_tol", 1e-12);
    opt.SetIntegerValue("max_iter", 500);
    // Ipopt relaxes all bounds by 1e-8 by default: the overshoot could exceed dx_max and
    // lambda, s go negative, which would hide the complementarity residual.
    opt.SetNumericValue("bound_relax_factor", 0.0);
    // The start is an exact KKT point of the inner QP: stay near it (the default barrier
    // 0.1 and bound push 1e-2 throw it away and cost ~40 iterations at c = 50).
    opt.SetNumericValue("mu_init", 1e-4);
    opt.SetNumericValue("bound_push", 1e-6);
    opt.SetNumericValue("bound_frac", 1e-6);
    // Initialize("") reads no ipopt.opt from the working directory.
    if (app->Initialize("") != Ipopt::Solve_Succeeded) throw NumericalError("Ipopt failed to initialise");

    IpoptResult res;
    // Scholtes relaxation lambda_i s_i <= eps, eps driven to 0; alpha(eps) - alpha is about
    // 0.1 eps on the paper crane. Each solve restarts from the previous one, multipliers
    // included.
    for (double eps : {1e-4, 1e-8, 1e-12}) {
        nlp->eps = eps;
        const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(nlp);
        res.status = status_name(st);
        res.iterations += IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
        if (st != Ipopt::Solve_Succeeded)
            throw NumericalError("Ipopt: " + res.status + " at complementarity relaxation eps = " + fmt(eps));
        res.eps = eps;
        opt.SetStringValue("warm_start_init_point", "yes");
        opt.SetNumericValue("mu_init", 1e-6);
        opt.SetNumericValue("warm_start_bound_push", 1e-9);
        opt.SetNumericValue("warm_start_mult_bound_push", 1e-9);
    }
    const Eigen::VectorXd& z = nlp->z();
    const Eigen::Index n = k.H.rows();
    res.alpha = z(0);
    res.complementarity = nlp->complementarity();
    res.overshoot = (res.alpha * k.d1 + k.Gv * z.segment(1, n)).maxCoeff();
    return res;
}

AlphaResult solve_alpha(const ReleaseProblem& rp, double dx_max) {
    AlphaResult r;
    r.dx_max = dx_max;
    r.bracketing = alpha_by_bracketing(rp, dx_max);
    r.ipopt = alpha_by_ipopt(rp, dx_max);
    if (std::abs(r.ipopt.alpha - r.bracketing.alpha) > agreement_tol)
        throw NumericalError("alpha: Ipopt gives " + fmt(r.ipopt.alpha) + " m/s, the bracketing search " +
                             fmt(r.bracketing.alpha) + " m/s (they must agree to 1e-6)");
    r.alpha = r.bracketing.alpha;
    r.at_alpha = predicted_overshoot(rp, r.alpha);
    r.reachable = predicted_overshoot(rp, rp.xdot_max).max;
    r.limit_active = r.reachable > dx_max;
    for (int row : r.at_alpha.U0.active) r.active_rows.push_back(rp.qp.row_names[row]);
    const int p = static_cast<int>(rp.F0.rows());
    if (r.at_alpha.peak_step == p)
        r.warning = "the predicted overshoot peaks at the last of the p = " + std::to_string(p) +
                    " steps: p may be too short to see the whole overshoot, and alpha too large (try a longer mpc.p)";
    return r;
}

std::vector<AlphaTableEntry> alpha_table(const ReleaseProblem& rp, int points, double dx_lo) {
    if (points < 2) throw InputError("alpha table: points = " + std::to_string(points) + ": must be >= 2");
    const double top = predicted_overshoot(rp, rp.xdot_max).max;
    if (!(dx_lo > 0 && dx_lo < top))
        throw InputError("alpha table: dx_max from " + fmt(dx_lo) + " m: must lie in the reachable range (0, " +
                         fmt(top) + ") m");
    std::vector<AlphaTableEntry> table;
    // f is monotone: the previous entry (alpha, its overshoot) brackets the next root from below.
    double alpha_lo = 0.0, overshoot_lo = predicted_overshoot(rp, 0.0).max;
    for (int j = 0; j + 1 < points; ++j) {
        const double dx = dx_lo + (top - dx_lo) * j / (points - 1);
        const RootSearch r = bracket_root(rp, dx, {alpha_lo, overshoot_lo - dx}, {rp.xdot_max, top - dx});
        table.push_back({dx, r.alpha});
        alpha_lo = r.alpha;
        overshoot_lo = r.f + dx;
    }
    table.push_back({top, rp.xdot_max});
    return table;
}

std::vector<ModellingChoice> modelling_choice_study(const CraneProblem& pb, double dx_max) {
    const double Ts = pb.mpc.Ts;
    auto alpha_of = [&](const ReleaseProblem& rp) { return alpha_by_bracketing(rp, dx_max).alpha; };
    auto with_model = [&](const DiscreteModel& d) { return release_problem(build_crane_qp(pb, d), pb); };
    auto tail_name = [](Tail t) { return std::string(t == Tail::Zero ? "zero" : "hold"); };
    std::vector<ModellingChoice> out;
    out.push_back({"baseline (file: ZOH, tail " + tail_name(pb.mpc.tail) +
                       ", cost 1/2 U'MU + N'U, A(2,4) = Cp/(l mC), g = " + fmt(pb.crane.g) + ")",
                   alpha_of(release_problem(pb))});
    out.push_back({"Euler discretisation", alpha_of(with_model(discretise_euler(linearise(pb.crane), Ts)))});

    CraneProblem other_tail = pb;
    other_tail.mpc.tail = pb.mpc.tail == Tail::Zero ? Tail::Hold : Tail::Zero;
    out.push_back({"tail " + tail_name(other_tail.mpc.tail), alpha_of(release_problem(other_tail))});

    // (19) prints argmin U'MU + N'U: the minimiser of 1/2 U'(2M)U + N'U.
    ReleaseProblem no_half = release_problem(pb);
    no_half.qp.H *= 2;
    out.push_back({"cost U'MU + N'U (no 1/2, as printed in (19))", alpha_of(no_half)});

    LinearModel printed = linearise(pb.crane);
    printed.A(1, 3) = pb.crane.Cp / pb.crane.mC;
    out.push_back({"A(2,4) = Cp/mC (as printed in (4))", alpha_of(with_model(discretise_zoh(printed, Ts)))});

    CraneProblem other_g = pb;
    other_g.crane.g = pb.crane.g == 9.80665 ? 9.81 : 9.80665;
    out.push_back({"g = " + fmt(other_g.crane.g), alpha_of(release_problem(other_g))});
    return out;
}

ClosedLoopCheck closed_loop_check(const CraneProblem& pb, const ReleaseProblem& rp, const JogScenario& jog) {
    auto run = [&](const Plant& plant) { return jog_overshoot(plant, online_mpc(rp.qp), jog, pb.mpc.Ts); };
    auto linear = std::async(std::launch::async, run, linear_plant(linearise(pb.crane)));
    ClosedLoopCheck c;
    c.nonlinear = run(nonlinear_plant(pb.crane));
    c.linear = linear.get();
    c.predicted = predicted_overshoot(rp, jog.alpha).max;
    return c;
}

}  // namespace empcc
