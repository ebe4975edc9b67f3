// Close calls of the engine's LPs settled at GLPK's optimal basis in 50 digits: the vertex
// and the duals of the basis are solved from the double data, and checked for primal and
// dual feasibility. Equivalent to the exact answer rounded to double wherever the check
// passes (the data are exact doubles; 50 digits leave ~30 to spare on these d <= 9 systems)
// and some 30x cheaper than CGAL's exact simplex from scratch, which remains the fallback.
#include "numerics/lp.hpp"

#include <boost/multiprecision/cpp_bin_float.hpp>
#include <boost/multiprecision/eigen.hpp>

namespace empcc::lp {

namespace {
using Precise = boost::multiprecision::cpp_bin_float_50;
using Mat = Eigen::Matrix<Precise, Eigen::Dynamic, Eigen::Dynamic>;
using Vec = Eigen::Matrix<Precise, Eigen::Dynamic, 1>;
const Precise feasibility_eps("1e-35");  // 50-digit rounding of O(1) data, with a wide margin
}  // namespace

bool verify_vertex(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                   const Eigen::VectorXd& c, const Bounds& bounds, const Basis& basis, Result& res) {
    const Eigen::Index d = G.cols();
    const Eigen::Index k = static_cast<Eigen::Index>(basis.rows.size() + basis.at_lower.size() + basis.at_upper.size());
    if (k != d) return false;
    // Each nonbasic constraint holds with equality at the vertex: M x = r.
    Mat M(d, d);
    Vec r(d);
    Eigen::Index i = 0;
    for (int p : basis.rows) {
        for (Eigen::Index j = 0; j < d; ++j) M(i, j) = G(rows[static_cast<std::size_t>(p)], j);
        r(i++) = w(rows[static_cast<std::size_t>(p)]);
    }
    for (const auto* cols : {&basis.at_lower, &basis.at_upper})
        for (int j : *cols) {
            M.row(i).setZero();
            M(i, j) = 1;
            r(i++) = cols == &basis.at_lower ? bounds.lo(j) : bounds.hi(j);
        }
    const Eigen::FullPivLU<Mat> lu(M);
    if (!lu.isInvertible()) return false;
    const Vec x = lu.solve(r);
    for (int row : rows) {
        Precise slack = w(row);
        for (Eigen::Index j = 0; j < d; ++j) slack -= G(row, j) * x(j);
        if (slack < -feasibility_eps) return false;
    }
    for (Eigen::Index j = 0; j < d; ++j)
        if (x(j) < bounds.lo(j) - feasibility_eps || x(j) > bounds.hi(j) + feasibility_eps) return false;
    // Duals: c = M' u, with u >= 0 for rows and upper bounds, u <= 0 for lower bounds.
    const Vec u = lu.transpose().solve(Vec(c.cast<Precise>()));
    const Eigen::Index nr = static_cast<Eigen::Index>(basis.rows.size()),
                       nl = static_cast<Eigen::Index>(basis.at_lower.size());
    for (Eigen::Index q = 0; q < d; ++q) {
        const bool lower = q >= nr && q < nr + nl;
        if (lower ? u(q) > feasibility_eps : u(q) < -feasibility_eps) return false;
    }
    res.status = Status::Optimal;
    res.x = x.cast<double>();
    res.value = static_cast<double>(Vec(c.cast<Precise>()).dot(x));
    return true;
}

}  // namespace empcc::lp
