// CGAL backend: CGAL::solve_linear_program on double input with exact type Gmpzf; the
// pricing strategy chooses between pure exact pricing and pricing filtered in double
// (exact only where the double filter cannot decide). No warm start.
#include "lp.hpp"

#include <CGAL/Gmpzf.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>

namespace empcc::bench {
namespace {

using ET = CGAL::Gmpzf;

mpq_class to_mpq(const ET& v) {
    mpq_class q{mpz_class(v.man())};
    if (v.exp() >= 0)
        mpq_mul_2exp(q.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(v.exp()));
    else
        mpq_div_2exp(q.get_mpq_t(), q.get_mpq_t(), static_cast<mp_bitcnt_t>(-v.exp()));
    return q;
}

struct CgalOptions {
    const char* name;
    CGAL::Quadratic_program_pricing_strategy pricing;
};

class CgalLp final : public LpSolver {
  public:
    explicit CgalLp(CgalOptions o) : o_(o) { opt_.set_pricing_strategy(o.pricing); }
    std::string name() const override { return o_.name; }
    bool exact() const override { return true; }
    std::vector<mpq_class> last_point_exact() const override { return last_; }

  protected:
    LpAnswer solve(const Eigen::VectorXd& c, double threshold) override {
        const std::vector<int> rows = rows_on();
        const int m = static_cast<int>(rows.size()), d = static_cast<int>(c.size());
        // Column-major copy of the rows that are on (CGAL reads A by columns).
        cols_.assign(static_cast<size_t>(d), std::vector<double>(static_cast<size_t>(m)));
        b_.resize(static_cast<size_t>(m));
        for (int r = 0; r < m; ++r) {
            b_[r] = rhs_(rows[r]);
            for (int j = 0; j < d; ++j) cols_[j][r] = A_(rows[r], j);
        }
        col_ptr_.resize(static_cast<size_t>(d));
        for (int j = 0; j < d; ++j) col_ptr_[j] = cols_[j].data();
        std::vector<double> obj(static_cast<size_t>(d));
        for (int j = 0; j < d; ++j) obj[j] = -c(j);  // CGAL minimises
        const std::vector<CGAL::Comparison_result> rel(static_cast<size_t>(m), CGAL::SMALLER);
        const std::vector<bool> finite(static_cast<size_t>(d), false);  // free variables
        const std::vector<double> zero(static_cast<size_t>(d), 0.0);
        CGAL::Linear_program_from_iterators<const double* const*, const double*, const CGAL::Comparison_result*,
                                            std::vector<bool>::const_iterator, const double*,
                                            std::vector<bool>::const_iterator, const double*, const double*>
            lp(d, m, col_ptr_.data(), b_.data(), rel.data(), finite.begin(), zero.data(), finite.begin(), zero.data(),
               obj.data());
        const CGAL::Quadratic_program_solution<ET> s = CGAL::solve_linear_program(lp, ET(), opt_);
        LpAnswer a;
        if (s.is_optimal())
            a.status = LpAnswer::Optimal;
        else if (s.is_infeasible())
            a.status = LpAnswer::Infeasible;
        else if (s.is_unbounded())
            a.status = LpAnswer::Unbounded;
        if (a.status == LpAnswer::Optimal) {
            const CGAL::Quotient<ET> value = -s.objective_value();
            a.value = CGAL::to_double(value);
            a.above = value > CGAL::Quotient<ET>(ET(threshold));
            const ET den = s.variables_common_denominator();
            const mpq_class qden = to_mpq(den);
            last_.clear();
            a.x.resize(d);
            int j = 0;
            for (auto it = s.variable_numerators_begin(); it != s.variable_numerators_end(); ++it, ++j) {
                last_.push_back(to_mpq(*it) / qden);
                a.x(j) = last_.back().get_d();
            }
        }
        return a;
    }

  private:
    CgalOptions o_;
    CGAL::Quadratic_program_options opt_;
    std::vector<std::vector<double>> cols_;
    std::vector<const double*> col_ptr_;
    std::vector<double> b_;
    std::vector<mpq_class> last_;
};

constexpr CgalOptions kCgal[] = {
    {"cgal-filtered", CGAL::QP_PARTIAL_FILTERED_DANTZIG},  // CGAL's default for double input
    {"cgal-exact-pricing", CGAL::QP_PARTIAL_DANTZIG},
};
template <int Index>
std::unique_ptr<LpSolver> make_cgal() {
    return std::make_unique<CgalLp>(kCgal[Index]);
}

}  // namespace

void register_cgal(std::vector<SolverFactory>& all) {
    all.push_back({kCgal[0].name, true, &make_cgal<0>});
    all.push_back({kCgal[1].name, true, &make_cgal<1>});
}

}  // namespace empcc::bench
