// Exact LPs through CGAL (Gmpzf arithmetic on the double data), the last resort of the
// engine's close calls (after lp_vertex.cpp): thin regions (radius 1e-8..1e-11) with
// near-parallel rows, where floating-point simplex codes stall or disagree in the 7th digit.
// About 30x slower than GLPK.
#include "numerics/lp.hpp"
#include "numerics/gmpzf_ratio.hpp"

#include <CGAL/Gmpzf.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>

#include <cmath>

namespace empcc::lp {

using ET = CGAL::Gmpzf;

Result maximize_exact(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                      const Eigen::VectorXd& c, const Bounds& bounds) {
    const int d = static_cast<int>(G.cols());
    CGAL::Quadratic_program<double> prog(CGAL::SMALLER, true, 0, true, 0);
    for (int j = 0; j < d; ++j) {
        prog.set_c(j, -c(j));  // CGAL minimises
        prog.set_l(j, std::isfinite(bounds.lo(j)), std::isfinite(bounds.lo(j)) ? bounds.lo(j) : 0);
        prog.set_u(j, std::isfinite(bounds.hi(j)), std::isfinite(bounds.hi(j)) ? bounds.hi(j) : 0);
    }
    for (std::size_t r = 0; r < rows.size(); ++r) {
        const int i = static_cast<int>(r);
        prog.set_b(i, w(rows[r]));
        for (int j = 0; j < d; ++j)
            if (G(rows[r], j) != 0.0) prog.set_a(j, i, G(rows[r], j));
    }
    CGAL::Quadratic_program_options options;
    options.set_pricing_strategy(CGAL::QP_DANTZIG);
    const auto s = CGAL::solve_linear_program(prog, ET(), options);
    Result res;
    if (s.is_infeasible()) {
        res.status = Status::Infeasible;
    } else if (s.is_unbounded()) {
        res.status = Status::Unbounded;
    } else if (s.is_optimal()) {
        res.status = Status::Optimal;
        res.x.resize(d);
        const ET den = s.variables_common_denominator();
        int j = 0;
        for (auto it = s.variable_numerators_begin(); it != s.variable_numerators_end(); ++it, ++j)
            res.x(j) = gmpzf_ratio(*it, den);
        res.value = c.dot(res.x);
    }
    return res;
}

}  // namespace empcc::lp
