// H-polytope geometry for the engine and the certificate (see polytope.hpp).
#include "numerics/polytope.hpp"

#include "core/hash.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace empcc::poly {

std::vector<int> all_rows(Eigen::Index m) {
    std::vector<int> rows(static_cast<std::size_t>(m));
    for (int i = 0; i < m; ++i) rows[i] = i;
    return rows;
}

lp::Bounds lp_bounds(const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
    const Eigen::VectorXd width = hi - lo;
    return {lo - width, hi + width};
}

namespace {

// max r over (x, r) s.t. Gr (x, r) <= wr, x in the box, -1 <= r <= 1: the radius column of
// Gr holds each row's norm (within the subspace the ball lives in). Exact when r is within
// close_call of *decide_at, the threshold the caller compares it with.
double max_radius(const Eigen::MatrixXd& Gr, const Eigen::VectorXd& wr, const lp::Bounds& box, Eigen::VectorXd* centre,
                  std::optional<double> decide_at) {
    const Eigen::Index d = Gr.cols() - 1;
    const std::vector<int> rows = all_rows(Gr.rows());
    const lp::Bounds bounds = lp::append(box, -1, 1);
    const Eigen::VectorXd c = Eigen::VectorXd::Unit(d + 1, d);
    const lp::Result r = decide_at ? lp::maximize_near(Gr, wr, rows, c, bounds, *decide_at, close_call)
                                   : lp::maximize(Gr, wr, rows, c, bounds);
    if (r.status != lp::Status::Optimal) return -1;
    if (centre) *centre = r.x.head(d);
    return r.x(d);
}

}  // namespace

double chebyshev(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& box, Eigen::VectorXd& centre,
                 std::optional<double> decide_at) {
    Eigen::MatrixXd Gr(G.rows(), G.cols() + 1);
    Gr << G, Eigen::VectorXd::Ones(G.rows());  // unit rows
    return max_radius(Gr, w, box, &centre, decide_at);
}

double centre_in_hyperplane(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const Eigen::RowVectorXd& h, double hw,
                            const lp::Bounds& box, Eigen::VectorXd* centre, std::optional<double> decide_at) {
    const Eigen::Index m = G.rows(), d = G.cols();
    Eigen::MatrixXd Gr(m + 2, d + 1);
    Eigen::VectorXd wr(m + 2);
    for (Eigen::Index i = 0; i < m; ++i) {
        Gr.row(i) << G.row(i), (G.row(i) - G.row(i).dot(h) * h).norm();
        wr(i) = w(i);
    }
    Gr.row(m) << h, 0;  // h x = hw as two inequalities
    wr(m) = hw;
    Gr.row(m + 1) << -h, 0;
    wr(m + 1) = -hw;
    return max_radius(Gr, wr, box, centre, decide_at);
}

void drop_row(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, int skip, Eigen::MatrixXd& Gout,
              Eigen::VectorXd& wout) {
    Gout.resize(G.rows() - 1, G.cols());
    wout.resize(G.rows() - 1);
    for (Eigen::Index i = 0, k = 0; i < G.rows(); ++i)
        if (i != skip) {
            Gout.row(k) = G.row(i);
            wout(k++) = w(i);
        }
}

double facet_centre(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, int f, const lp::Bounds& box,
                    Eigen::VectorXd& centre) {
    Eigen::MatrixXd Gf;
    Eigen::VectorXd wf;
    drop_row(G, w, f, Gf, wf);
    return centre_in_hyperplane(Gf, wf, G.row(f), w(f), box, &centre, 0);
}

namespace {

// The box from the largest value of +-x_i: bound(c) >= max c'x (false: none), widened by
// close_call.
template <class Bound>
BoundingBox box_of(Eigen::Index d, const Bound& bound) {
    BoundingBox box;
    box.lo.resize(d);
    box.hi.resize(d);
    for (Eigen::Index i = 0; i < d && box.valid; ++i)
        for (const double sign : {1.0, -1.0}) {
            double v = 0;
            if (!bound(Eigen::VectorXd(sign * Eigen::VectorXd::Unit(d, i)), v)) {
                box.valid = false;
                break;
            }
            (sign > 0 ? box.hi(i) : box.lo(i)) = sign * (v + close_call * (1 + std::abs(v)));
        }
    return box;
}

}  // namespace

BoundingBox bounding_box(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& bounds) {
    const std::vector<int> rows = all_rows(G.rows());
    return box_of(G.cols(), [&](const Eigen::VectorXd& c, double& v) {
        const lp::Result r = lp::maximize(G, w, rows, c, bounds);
        v = r.value;
        return r.status == lp::Status::Optimal;
    });
}

BoundingBox outer_box(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& bounds) {
    const std::vector<int> rows = all_rows(G.rows());
    return box_of(G.cols(), [&](const Eigen::VectorXd& c, double& v) {
        v = lp::upper_bound(G, w, rows, c, bounds);
        return true;
    });
}

// Clarkson's redundancy removal: an LP only over the facets found so far plus the row under
// test; a non-redundant row gives a point outside, and the ray from the interior point x0 to
// it crosses a facet first. Returns the facet rows, ascending.
std::vector<int> facets(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const lp::Bounds& bounds,
                        const Eigen::VectorXd& x0) {
    const int m = static_cast<int>(G.rows());
    const Eigen::VectorXd slack0 = w - G * x0;  // > 0: x0 is interior
    std::vector<int> found;
    std::vector<char> is_facet(static_cast<std::size_t>(m), 0);
    Eigen::VectorXd w_relaxed = w;
    const BoundingBox box = outer_box(G, w, bounds);
    std::vector<int> rows;
    // Row j is implied by a facet f when w_f + max over the box of (G_j - G_f) x < w_j: the
    // cart-velocity rows of neighbouring steps are such near-parallel copies.
    const auto implied = [&](int j) {
        for (int f : found)
            if (w(f) + box.max_of(G.row(j) - G.row(f)) < w(j)) return true;
        return false;
    };
    for (int j = 0; j < m; ++j) {
        if (box.valid && box.max_of(G.row(j)) < w(j)) continue;  // out of reach: redundant
        if (box.valid && implied(j)) continue;
        while (!is_facet[j]) {
            rows.assign(found.begin(), found.end());
            rows.push_back(j);
            w_relaxed(j) = w(j) + 1;  // bound the LP in direction G_j
            const lp::Result r = lp::maximize_near(G, w_relaxed, rows, G.row(j).transpose(), bounds, w(j), close_call);
            w_relaxed(j) = w(j);
            if (r.status != lp::Status::Optimal || r.value <= w(j) + facet_tol * (1 + std::abs(w(j))))
                break;  // redundant
            // First row crossed by the ray x0 + t (x* - x0), t in (0, 1].
            const Eigen::VectorXd dir = r.x - x0;
            int hit = j;
            double t_hit = std::numeric_limits<double>::infinity();
            for (int i = 0; i < m; ++i) {
                const double rate = G.row(i).dot(dir);
                if (rate <= 0) continue;
                const double t = slack0(i) / rate;
                if (t < t_hit) {
                    t_hit = t;
                    hit = i;
                }
            }
            if (is_facet[hit]) break;  // numerically a tie with a known facet: j is redundant
            is_facet[hit] = 1;
            found.insert(std::lower_bound(found.begin(), found.end(), hit), hit);
        }
    }
    return found;
}

namespace {

std::size_t binomial(std::size_t m, std::size_t k, std::size_t cap) {
    if (k > m) return 0;
    std::size_t c = 1;
    for (std::size_t i = 1; i <= k; ++i) {
        c = c * (m - k + i) / i;  // exact: c stays a binomial coefficient
        if (c > cap) return cap + 1;
    }
    return c;
}

}  // namespace

bool vertices(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, double tol, std::size_t max_subsets,
              Eigen::MatrixXd& V) {
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 8>;  // no heap
    using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 8, 1>;
    const Eigen::Index m = G.rows(), d = G.cols();
    if (d > 8 || binomial(static_cast<std::size_t>(m), static_cast<std::size_t>(d), max_subsets) > max_subsets)
        return false;
    std::vector<Eigen::VectorXd> found;
    std::vector<Eigen::Index> pick(static_cast<std::size_t>(d));
    for (Eigen::Index i = 0; i < d; ++i) pick[i] = i;
    Small A(d, d);
    SmallVec b(d);
    while (d > 0 && m >= d) {
        for (Eigen::Index i = 0; i < d; ++i) {
            A.row(i) = G.row(pick[i]);
            b(i) = w(pick[i]);
        }
        const Eigen::PartialPivLU<Small> lu(A);
        if (lu.rcond() > 1e-10) {  // otherwise the rows do not meet in one point (numerically)
            const SmallVec x = lu.solve(b);
            Eigen::Index r = 0;
            while (r < m && G.row(r).dot(x) - w(r) <= tol) ++r;
            const auto same = [&](const Eigen::VectorXd& y) { return (y - x).cwiseAbs().maxCoeff() <= tol; };
            if (r == m && std::none_of(found.begin(), found.end(), same)) found.emplace_back(x);
        }
        Eigen::Index i = d - 1;  // next subset in lexicographic order
        while (i >= 0 && pick[i] == m - d + i) --i;
        if (i < 0) break;
        ++pick[i];
        for (Eigen::Index j = i + 1; j < d; ++j) pick[j] = pick[j - 1] + 1;
    }
    V.resize(d, static_cast<Eigen::Index>(found.size()));
    for (std::size_t k = 0; k < found.size(); ++k) V.col(static_cast<Eigen::Index>(k)) = found[k];
    return true;
}

}  // namespace empcc::poly
