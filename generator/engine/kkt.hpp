// Internal: the KKT solution of one active set of the mpQP, and the candidate rows of its
// critical region, written once for a scalar type T; the engine instantiates it with a
// 50-digit float (kkt_precise.cpp). The thin regions between consecutive cart-velocity rows
// have S_W with condition numbers of 1e10 and more; in double their laws and facets are
// wrong, and even well-conditioned sets gave facet rows off by ~1e-9.
#pragma once
#include "core/error.hpp"
#include "engine/mpqp.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace empcc::kkt {

using ActiveSet = std::vector<std::uint16_t>;

// (largest / smallest Cholesky pivot)^2: an estimate (a lower bound) of the condition number
// of the factored matrix.
template <class Mat>
double condition_estimate(const Eigen::LLT<Mat>& llt) {
    using T = typename Mat::Scalar;
    const auto piv = llt.matrixLLT().diagonal();
    const double ratio = static_cast<double>(T(piv.maxCoeff() / piv.minCoeff()));
    return ratio * ratio;
}

// Products of H^{-1} needed by every KKT solve, computed once for the mpQP.
template <class T>
struct Products {
    using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
    using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    Mat HinvAt;  // H^{-1} A'          n x m
    Mat AHinvAt;  // A H^{-1} A'        m x m
    Mat HinvF;  // H^{-1} F           n x d
    Vec Hinvf;  // H^{-1} f
    Mat AHinvF;  // A H^{-1} F         m x d
    Vec AHinvf;  // A H^{-1} f
    Mat S;
    Vec b;
    Eigen::VectorXd box_lo, box_hi;
    // For candidate_rows: the row products again as unevaluated sums hi + lo of doubles
    // (double-double), and S, b as the double data they are.
    Eigen::MatrixXd AHinvAt_hi, AHinvAt_lo, AHinvF_hi, AHinvF_lo, S_data;
    Eigen::VectorXd AHinvf_hi, AHinvf_lo, b_data;
    double condition_H = 1;  // condition_estimate of H

    explicit Products(const MpQP& q)
        : S(q.S.cast<T>()), b(q.b.cast<T>()), box_lo(q.theta_box.lo), box_hi(q.theta_box.hi), S_data(q.S), b_data(q.b) {
        const Mat A = q.A.cast<T>();
        const Eigen::LLT<Mat> llt(q.H.cast<T>());
        if (llt.info() != Eigen::Success) throw NumericalError("mpQP: H is not positive definite");
        condition_H = condition_estimate(llt);
        HinvAt = llt.solve(A.transpose());
        AHinvAt = A * HinvAt;
        HinvF = llt.solve(q.F.cast<T>());
        Hinvf = llt.solve(q.f.cast<T>());
        AHinvF = A * HinvF;
        AHinvf = A * Hinvf;
        split(AHinvAt, AHinvAt_hi, AHinvAt_lo);
        split(AHinvF, AHinvF_hi, AHinvF_lo);
        split(AHinvf, AHinvf_hi, AHinvf_lo);
    }
    template <class M, class D>
    static void split(const M& x, D& hi, D& lo) {
        hi = x.template cast<double>();
        lo = (x - hi.template cast<T>()).template cast<double>();
    }
    Eigen::Index n_rows() const { return AHinvAt.rows(); }
};

template <class T>
struct Law {
    typename Products<T>::Mat K, L;  // U = K theta + k, lambda_W = L theta + l
    typename Products<T>::Vec k, l;
    double condition = 1;  // condition_estimate of S_W
};

enum class Conditioning { Good, Poor };

// KKT of active set W: lambda = L theta + l with L = -S_W^{-1}(A_W H^-1 F + S_W),
// l = -S_W^{-1}(A_W H^-1 f + b_W), S_W = A_W H^-1 A_W'; U = -H^-1(f + F theta + A_W' lambda).
// Poor when a Cholesky pivot of S_W is below min_pivot times the largest (or it fails).
template <class T>
Conditioning solve_law(const Products<T>& P, const ActiveSet& W, double min_pivot, Law<T>& law) {
    using Mat = typename Products<T>::Mat;
    using Vec = typename Products<T>::Vec;
    const Eigen::Index k = static_cast<Eigen::Index>(W.size()), d = P.HinvF.cols();
    Mat SW(k, k), rhsL(k, d);
    Vec rhsl(k);
    for (Eigen::Index i = 0; i < k; ++i) {
        for (Eigen::Index j = 0; j < k; ++j) SW(i, j) = P.AHinvAt(W[i], W[j]);
        rhsL.row(i) = P.AHinvF.row(W[i]) + P.S.row(W[i]);
        rhsl(i) = P.AHinvf(W[i]) + P.b(W[i]);
    }
    if (k > 0) {
        const Eigen::LLT<Mat> llt(SW);
        if (llt.info() != Eigen::Success) return Conditioning::Poor;
        const Vec piv = Mat(llt.matrixL()).diagonal();
        if (piv.minCoeff() < T(min_pivot) * piv.maxCoeff()) return Conditioning::Poor;
        law.condition = condition_estimate(llt);
        law.L = -llt.solve(rhsL);
        law.l = -llt.solve(rhsl);
    } else {
        law.L.resize(0, d);
        law.l.resize(0);
    }
    Mat HinvAtW(P.HinvAt.rows(), k);
    for (Eigen::Index i = 0; i < k; ++i) HinvAtW.col(i) = P.HinvAt.col(W[i]);
    law.K = -(P.HinvF + HinvAtW * law.L);
    law.k = -(P.Hinvf + HinvAtW * law.l);
    return Conditioning::Good;
}

template <class T>
AffineLaw to_double(const Law<T>& law) {
    return {law.K.template cast<double>(), law.k.template cast<double>(), law.L.template cast<double>(),
            law.l.template cast<double>()};
}

// Candidate H-representation of the critical region of W (unit rows), before redundancy
// removal: inactive rows stay feasible, multipliers stay >= 0, theta stays in the box.
struct Candidate {
    Eigen::MatrixXd G;
    Eigen::VectorXd w;
    std::vector<FacetSource> source;
    bool empty = false;  // a row with zero normal and negative offset, or one the box rules out
};

// Appends g theta <= w (normal length norm) to c as a unit row (g, w rounded to double once
// their cancellation is over: the unit row is then within a few ulps of the exact one).
inline void push_row(Candidate& c, const Eigen::RowVectorXd& g, double norm, double w, FacetSource s) {
    const Eigen::Index n = static_cast<Eigen::Index>(c.source.size());
    c.G.row(n) = g / norm;
    c.w(n) = w / norm;
    c.source.push_back(s);
}

// Normal shorter than zero_normal: without short_row's rule, such a row has none.
inline bool is_short(double norm, double w) { return norm < Tolerances::zero_normal * (1 + std::abs(w)); }

// A row with no normal (0 theta <= w: always or never true) is left out, and empties c if it
// fails.
inline void zero_normal_row(Candidate& c, double w) {
    if (w < -Tolerances::redundant_row) c.empty = true;
}

inline void add_row(Candidate& c, const Eigen::RowVectorXd& g, double w, FacetSource s) {
    const double norm = g.norm();
    if (is_short(norm, w)) return zero_normal_row(c, w);
    push_row(c, g, norm, w, s);
}
// Double-double accumulation (Dekker, Knuth: two_sum and an fma two_prod, ~106 bits): the
// rows of the inactive constraints cancel by up to ~1e12 in the thin slabs, which leaves
// ~1e-20 of them, far below their rounding to double.
struct DoubleDouble {
    double hi = 0, lo = 0;
    void add(double a) {
        const double s = hi + a, bb = s - hi;
        lo += (hi - (s - bb)) + (a - bb);
        hi = s;
    }
    void add(double a_hi, double a_lo) {
        add(a_hi);
        lo += a_lo;
    }
    void add_product(double a_hi, double a_lo, double b_hi, double b_lo) {
        const double p = a_hi * b_hi;
        add(p);
        lo += std::fma(a_hi, b_hi, -p) + (a_hi * b_lo + a_lo * b_hi);
    }
    double value() const { return hi + lo; }
};

// Short inactive row r of W (g theta <= w from double-double). Rows that stay active to ~1e-15
// over the box (cart velocity at a steady state in long move blocks) still cut the regions
// where the active set changes, and without them the regions of neighbouring bases overlap. So
// the row's rounding is estimated from its terms' magnitudes: the 50-digit law's grows with the
// condition of H and S_W, double-double adds its own per term (an estimate: the certificate
// checks what it leads to). A row that only 50 digits resolve is formed again in them, unless
// double-double finds it at its rounding's level (an exact zero, as most short rows are). A row
// resolved to Tolerances::resolved of its length is kept, unless the box decides it beyond the
// rounding; the others have no normal.
template <class T>
void short_row(Candidate& c, const Products<T>& P, const ActiveSet& W, const Law<T>& law, const Eigen::MatrixXd& L_hi,
               const Eigen::VectorXd& l_hi, Eigen::Index r, Eigen::RowVectorXd g, double w) {
    const Eigen::Index k = static_cast<Eigen::Index>(W.size());
    double mag = std::abs(P.b_data(r)) + std::abs(P.AHinvf_hi(r));  // the largest sum of term magnitudes
    for (Eigen::Index j = 0; j < k; ++j) mag += std::abs(P.AHinvAt_hi(r, W[j]) * l_hi(j));
    for (Eigen::Index col = 0; col < g.size(); ++col) {
        double m = std::abs(P.AHinvF_hi(r, col)) + std::abs(P.S_data(r, col));
        for (Eigen::Index j = 0; j < k; ++j) m += std::abs(P.AHinvAt_hi(r, W[j]) * L_hi(j, col));
        mag = std::max(mag, m);
    }
    const double precise = Tolerances::precise_rounding * P.condition_H * law.condition * mag;
    const double dd = Tolerances::dd_rounding * static_cast<double>(k + 2) * mag;
    double err = precise + dd, norm = g.norm();
    if (norm * Tolerances::resolved < err && norm > Tolerances::dd_noise * dd &&
        norm * Tolerances::resolved >= precise) {
        const Eigen::Matrix<T, 1, Eigen::Dynamic> AW = P.AHinvAt(r, W);
        g = (-(P.AHinvF.row(r) + AW * law.L + P.S.row(r))).template cast<double>();
        w = static_cast<double>(T(P.b(r) + P.AHinvf(r) + (AW * law.l)(0)));
        err = precise;
        norm = g.norm();
    }
    if (norm * Tolerances::resolved < err || !is_short(norm, w)) {
        if (is_short(norm, w))
            zero_normal_row(c, w);
        else
            push_row(c, g, norm, w, {FacetSource::Primal, static_cast<std::uint16_t>(r)});
        return;
    }
    double top = 0, bottom = 0;  // max and min of g theta over the box
    for (Eigen::Index i = 0; i < g.size(); ++i) {
        top += std::max(g(i) * P.box_lo(i), g(i) * P.box_hi(i));
        bottom += std::min(g(i) * P.box_lo(i), g(i) * P.box_hi(i));
    }
    if (w >= top + err) return;  // holds all over the box
    if (w < bottom - err) {
        c.empty = true;
        return;
    }
    push_row(c, g, norm, w, {FacetSource::Primal, static_cast<std::uint16_t>(r)});
}

template <class T>
Candidate candidate_rows(const Products<T>& P, const ActiveSet& W, const Law<T>& law) {
    const Eigen::Index m = P.n_rows(), d = P.HinvF.cols(), k = static_cast<Eigen::Index>(W.size());
    Eigen::MatrixXd L_hi, L_lo;
    Eigen::VectorXd l_hi, l_lo;
    Products<T>::split(law.L, L_hi, L_lo);
    Products<T>::split(law.l, l_hi, l_lo);

    Candidate c;
    c.G.resize(m + 2 * d, d);  // inactive rows + multipliers = m, plus the box
    c.w.resize(c.G.rows());
    Eigen::RowVectorXd g(d);
    std::size_t next_active = 0;
    for (Eigen::Index r = 0; r < m; ++r) {
        if (next_active < W.size() && W[next_active] == r) {
            ++next_active;
            continue;
        }
        // Row r of A K - S, and b - A k: -(A H^-1 F + A H^-1 A_W' L) - S and b + A H^-1 f + A H^-1 A_W' l.
        for (Eigen::Index col = 0; col < d; ++col) {
            DoubleDouble e;
            e.add(P.AHinvF_hi(r, col), P.AHinvF_lo(r, col));
            for (Eigen::Index j = 0; j < k; ++j)
                e.add_product(P.AHinvAt_hi(r, W[j]), P.AHinvAt_lo(r, W[j]), L_hi(j, col), L_lo(j, col));
            e.add(P.S_data(r, col));
            g(col) = -e.value();
        }
        DoubleDouble e;
        e.add(P.b_data(r));
        e.add(P.AHinvf_hi(r), P.AHinvf_lo(r));
        for (Eigen::Index j = 0; j < k; ++j)
            e.add_product(P.AHinvAt_hi(r, W[j]), P.AHinvAt_lo(r, W[j]), l_hi(j), l_lo(j));
        const double norm = g.norm(), w = e.value();
        if (is_short(norm, w))
            short_row(c, P, W, law, L_hi, l_hi, r, g, w);
        else
            push_row(c, g, norm, w, {FacetSource::Primal, static_cast<std::uint16_t>(r)});
    }
    for (Eigen::Index j = 0; j < k; ++j)
        add_row(c, -L_hi.row(j), l_hi(j), {FacetSource::Dual, static_cast<std::uint16_t>(j)});
    for (Eigen::Index i = 0; i < d; ++i) {
        const Eigen::RowVectorXd e = Eigen::RowVectorXd::Unit(d, i);
        add_row(c, e, P.box_hi(i), {FacetSource::Box, static_cast<std::uint16_t>(2 * i + 1)});
        add_row(c, -e, -P.box_lo(i), {FacetSource::Box, static_cast<std::uint16_t>(2 * i)});
    }
    const Eigen::Index n = static_cast<Eigen::Index>(c.source.size());
    c.G.conservativeResize(n, d);
    c.w.conservativeResize(n);
    return c;
}

// The KKT solve and candidate rows in 50 significant digits (kkt_precise.cpp). The products
// are formed on first use. False if W is dependent (pivot ratio below
// Tolerances::kkt_min_pivot).
class PreciseKkt {
  public:
    explicit PreciseKkt(const MpQP& qp);
    ~PreciseKkt();
    bool solve(const ActiveSet& W, AffineLaw& law, Candidate* rows) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace empcc::kkt
