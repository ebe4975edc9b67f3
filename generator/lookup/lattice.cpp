#include "lookup/lattice.hpp"

#include "core/sampling.hpp"

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "numerics/lp.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>

namespace empcc {

namespace {

using Bits = std::vector<std::uint64_t>;

Bits make_bits(std::size_t n) { return Bits((n + 63) / 64, 0); }
void set_bit(Bits& b, std::size_t i) { b[i / 64] |= std::uint64_t{1} << (i % 64); }
bool test_bit(const Bits& b, std::size_t i) { return (b[i / 64] >> (i % 64)) & 1U; }
std::size_t count_and(const Bits& a, const Bits& b) {
    std::size_t n = 0;
    for (std::size_t w = 0; w < a.size(); ++w) n += static_cast<std::size_t>(__builtin_popcountll(a[w] & b[w]));
    return n;
}
std::size_t count(const Bits& a) {
    std::size_t n = 0;
    for (std::uint64_t w : a) n += static_cast<std::size_t>(__builtin_popcountll(w));
    return n;
}
bool any(const Bits& a) {
    for (std::uint64_t w : a)
        if (w) return true;
    return false;
}

// Which laws lie above (min over the region of l - l_b >= -eps) and below (max <= eps) the
// region's own law l_b.
struct Classified {
    Bits above, below;  // over laws
    std::size_t lps = 0;
};

Classified classify(const LawRegion& r, const std::vector<FirstMoveLaw>& laws, const lp::Bounds& bounds,
                    double eps_rel) {
    const std::size_t M = laws.size();
    Classified out{make_bits(M), make_bits(M), 0};
    const FirstMoveLaw& own = laws[static_cast<std::size_t>(r.law)];
    const poly::BoundingBox bb = poly::bounding_box(r.G, r.w, bounds);
    const std::vector<int> rows = poly::all_rows(r.G.rows());
    for (std::size_t l = 0; l < M; ++l) {
        if (static_cast<int>(l) == r.law) {
            set_bit(out.above, l);
            set_bit(out.below, l);
            continue;
        }
        const Eigen::RowVectorXd dK = laws[l].K0 - own.K0;
        const double dk = laws[l].k0 - own.k0;
        double hi = std::numeric_limits<double>::infinity(), lo = -hi;
        if (bb.valid) {
            hi = bb.max_of(dK) + dk;
            lo = -bb.max_of(-dK) + dk;
        }
        const double scale = bb.valid ? std::max(std::abs(lo), std::abs(hi))
                                      : dK.cwiseAbs().sum() * bounds.hi.cwiseAbs().maxCoeff() + std::abs(dk);
        const double eps = eps_rel * (1 + scale);
        const double at_centre = dK.dot(r.center) + dk;
        bool above = lo >= -eps, below = hi <= eps;
        bool above_known = above || at_centre < -eps, below_known = below || at_centre > eps;
        if (!above_known) {
            const lp::Result res = lp::maximize(r.G, r.w, rows, -dK.transpose(), bounds);
            ++out.lps;
            if (res.status != lp::Status::Optimal)
                throw NumericalError("lattice: the LP for law " + std::to_string(l) + " over a region failed");
            above = -res.value + dk >= -eps;
        }
        if (!below_known) {
            const lp::Result res = lp::maximize(r.G, r.w, rows, dK.transpose(), bounds);
            ++out.lps;
            if (res.status != lp::Status::Optimal)
                throw NumericalError("lattice: the LP for law " + std::to_string(l) + " over a region failed");
            below = res.value + dk <= eps;
        }
        if (above) set_bit(out.above, l);
        if (below) set_bit(out.below, l);
    }
    return out;
}

// max over R of min_{j in T} (l_j - l_b)(theta), by one LP in (theta, t): t <= (l_j - l_b)
// for j in T, theta in R. At most eps (within the LP's accuracy) certifies that the min over T
// lies below l_b everywhere in R.
double max_min_gap(const LawRegion& R, int b, const std::vector<int>& T, const std::vector<FirstMoveLaw>& laws,
                   const lp::Bounds& bounds, double t_bound) {
    const Eigen::Index d = R.G.cols(), m = R.G.rows(), n = static_cast<Eigen::Index>(T.size());
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(m + n, d + 1);
    Eigen::VectorXd w(m + n);
    G.topLeftCorner(m, d) = R.G;
    w.head(m) = R.w;
    const FirstMoveLaw& own = laws[static_cast<std::size_t>(b)];
    for (Eigen::Index k = 0; k < n; ++k) {
        const FirstMoveLaw& l = laws[static_cast<std::size_t>(T[static_cast<std::size_t>(k)])];
        G.block(m + k, 0, 1, d) = -(l.K0 - own.K0);
        G(m + k, d) = 1;
        w(m + k) = l.k0 - own.k0;
    }
    Eigen::VectorXd c = Eigen::VectorXd::Zero(d + 1);
    c(d) = 1;
    const lp::Result r = lp::maximize(G, w, poly::all_rows(G.rows()), c, lp::append(bounds, -t_bound, t_bound));
    if (r.status != lp::Status::Optimal) throw NumericalError("lattice: the LP certifying a fallback term failed");
    return r.value;
}

}  // namespace

double LatticePWA::eval(const std::vector<FirstMoveLaw>& laws, const Eigen::VectorXd& theta) const {
    std::vector<double> v(laws.size(), 0);
    std::vector<char> done(laws.size(), 0);
    double best = -std::numeric_limits<double>::infinity();
    for (const std::vector<int>& t : terms) {
        double m = std::numeric_limits<double>::infinity();
        for (int j : t) {
            const std::size_t s = static_cast<std::size_t>(j);
            if (!done[s]) {
                v[s] = laws[s].at(theta);
                done[s] = 1;
            }
            m = std::min(m, v[s]);
        }
        best = std::max(best, m);
    }
    return best;
}

std::size_t LatticePWA::entries() const {
    std::size_t n = 0;
    for (const auto& t : terms) n += t.size();
    return n;
}

std::size_t LatticePWA::laws_used() const {
    std::set<int> s;
    for (const auto& t : terms) s.insert(t.begin(), t.end());
    return s.size();
}

LatticePWA build_lattice(const FirstMovePartition& p, const LatticeOptions& opt, LatticeStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    LatticeStats st;
    LatticePWA out;
    out.n_theta = static_cast<int>(p.box.lo.size());
    out.n_laws = p.laws.size();
    const std::size_t M = p.laws.size();
    std::vector<const LawRegion*> R;
    for (const LawRegion& r : p.regions)
        if (r.law != p.no_law() && r.radius > opt.thin_radius) R.push_back(&r);
    const std::size_t N = R.size();
    st.regions = N;
    st.pairs = N * M;
    const lp::Bounds bounds = poly::lp_bounds(p.box.lo, p.box.hi);
    // |l_j - l_b| over the LP bounds: the range of the certificate's t
    double t_bound = 1;
    for (const FirstMoveLaw& l : p.laws)
        t_bound = std::max(t_bound, 2 * (l.K0.cwiseAbs().sum() * std::max(bounds.lo.cwiseAbs().maxCoeff(),
                                                                           bounds.hi.cwiseAbs().maxCoeff()) +
                                         std::abs(l.k0)));

    double cert_tol = opt.cert_tol;
    if (cert_tol <= 0) {
        cert_tol = 1e-6;
        for (const FirstMoveLaw& l : p.laws) cert_tol = std::max(cert_tol, 1e-6 * std::abs(l.k0));
    }

    std::vector<Classified> cls(N);
    parallel(opt.threads, N, [&](std::size_t i) { cls[i] = classify(*R[i], p.laws, bounds, opt.eps_rel); });
    for (const Classified& c : cls) {
        st.lps += c.lps;
        st.full_entries += count(c.above);
    }
    st.full_terms = N;

    // below_col[l]: the regions whose own law l lies below everywhere in them.
    std::vector<Bits> below_col(M, make_bits(N));
    for (std::size_t m = 0; m < N; ++m)
        for (std::size_t l = 0; l < M; ++l)
            if (test_bit(cls[m].below, l)) set_bit(below_col[l], m);

    // A term for polytope P of law a with above set C: a, then laws of C until every region
    // has a law of the term below its own law everywhere in it. The regions no single law of
    // C settles get every law of C that is below their law somewhere, and one LP each
    // certifies the term's min below their law there; those it does not certify come back.
    auto term_of = [&](int a, const Bits& C, std::vector<int>& T, LatticeStats& st) {
        std::vector<std::size_t> bad;
        T.assign(1, a);
        if (!opt.reduce_literals) {
            for (std::size_t l = 0; l < M; ++l)
                if (static_cast<int>(l) != a && test_bit(C, l)) T.push_back(static_cast<int>(l));
            return bad;
        }
        Bits open = make_bits(N);  // regions not yet settled
        for (std::size_t m = 0; m < N; ++m)
            if (!test_bit(below_col[static_cast<std::size_t>(a)], m)) set_bit(open, m);
        Bits in = make_bits(M);
        set_bit(in, static_cast<std::size_t>(a));
        while (any(open)) {
            std::size_t best = M, best_n = 0;
            for (std::size_t l = 0; l < M; ++l) {
                if (!test_bit(C, l) || test_bit(in, l)) continue;
                const std::size_t n = count_and(below_col[l], open);
                if (n > best_n) best = l, best_n = n;
            }
            if (best == M) {
                std::vector<std::size_t> fell;
                for (std::size_t m = 0; m < N; ++m) {
                    if (!test_bit(open, m)) continue;
                    fell.push_back(m);
                    for (std::size_t l = 0; l < M; ++l)
                        if (test_bit(C, l) && !test_bit(in, l) && !test_bit(cls[m].above, l)) {
                            set_bit(in, l);
                            T.push_back(static_cast<int>(l));
                        }
                }
                for (std::size_t m : fell) {
                    ++st.hit_fallbacks;
                    const double gap = max_min_gap(*R[m], R[m]->law, T, p.laws, bounds, t_bound);
                    st.worst_gap = std::max(st.worst_gap, gap);
                    if (gap > cert_tol) bad.push_back(m);
                }
                break;
            }
            set_bit(in, best);
            T.push_back(static_cast<int>(best));
            for (std::size_t w = 0; w < open.size(); ++w) open[w] &= ~below_col[best][w];
        }
        return bad;
    };

    // Where a region's above set cannot make a term (the theorem needs regions on which the
    // laws keep one order, Wen et al.'s unique-order regions), the region is split by the
    // hyperplane where a law crossing its law inside it meets it (preferring one below the
    // first region left unsettled), and each piece, with its larger above set, gets its own
    // term; up to max_split_depth times.
    std::vector<std::vector<int>> term(N);
    std::vector<std::vector<std::vector<int>>> forced(N);  // the pieces' terms of a split region
    std::function<void(const LawRegion&, const Classified&, std::vector<std::size_t>, int,
                       std::vector<std::vector<int>>&, LatticeStats&, std::size_t&)>
        split = [&](const LawRegion& P, const Classified& cP, std::vector<std::size_t> bad, int depth,
                    std::vector<std::vector<int>>& outs, LatticeStats& st, std::size_t& pieces) {
            std::size_t j = M;
            for (std::size_t l = 0; l < M && j == M; ++l)
                if (!test_bit(cP.above, l) && !test_bit(cP.below, l) && test_bit(below_col[l], bad.front())) j = l;
            for (std::size_t l = 0; l < M && j == M; ++l)
                if (!test_bit(cP.above, l) && !test_bit(cP.below, l)) j = l;
            if (depth >= opt.max_split_depth || j == M || pieces >= opt.max_pieces) {
                st.uncertified += bad.size();
                (j == M ? st.unsplittable : st.split_depth_reached) += 1;
                std::vector<int> T;
                term_of(P.law, cP.above, T, st);
                outs.push_back(T);  // kept, uncertified
                return;
            }
            ++st.splits;
            pieces += 2;
            const FirstMoveLaw& la = p.laws[static_cast<std::size_t>(P.law)];
            const FirstMoveLaw& lj = p.laws[j];
            Eigen::RowVectorXd n = la.K0 - lj.K0;  // (l_a - l_j) <= 0: l_j above
            double off = lj.k0 - la.k0;
            const double norm = n.norm();
            n /= norm;
            off /= norm;
            for (int side = 0; side < 2; ++side) {
                LawRegion Q;
                Q.G.resize(P.G.rows() + 1, P.G.cols());
                Q.w.resize(P.G.rows() + 1);
                Q.G << P.G, (side == 0 ? n : Eigen::RowVectorXd(-n));
                Q.w << P.w, (side == 0 ? off : -off);
                Q.law = P.law;
                Q.radius = poly::chebyshev(Q.G, Q.w, bounds, Q.center);
                // a piece no thicker than the slivers left out needs no term of its own either
                if (!(Q.radius > std::max(opt.thin_radius, 1e-12))) {
                    ++st.thin_pieces;
                    continue;
                }
                const Classified cQ = classify(Q, p.laws, bounds, opt.eps_rel);
                st.lps += cQ.lps;
                std::vector<int> T;
                std::vector<std::size_t> badQ = term_of(P.law, cQ.above, T, st);
                if (badQ.empty())
                    outs.push_back(T);
                else
                    split(Q, cQ, badQ, depth + 1, outs, st, pieces);
            }
        };
    // each region on its own (its figures merged after, in order: the same on any thread count)
    std::vector<LatticeStats> own(N);
    parallel(opt.threads, N, [&](std::size_t i) {
        std::vector<std::size_t> bad = term_of(R[i]->law, cls[i].above, term[i], own[i]);
        std::size_t pieces = 0;
        if (!bad.empty()) split(*R[i], cls[i], bad, 0, forced[i], own[i], pieces);
    });
    for (const LatticeStats& o : own) {
        st.lps += o.lps;
        st.hit_fallbacks += o.hit_fallbacks;
        st.uncertified += o.uncertified;
        st.worst_gap = std::max(st.worst_gap, o.worst_gap);
        st.splits += o.splits;
        st.unsplittable += o.unsplittable;
        st.split_depth_reached += o.split_depth_reached;
        st.thin_pieces += o.thin_pieces;
    }

    // Distinct terms (sorted law sets), then a greedy cover: term k serves region i when all
    // of its laws lie above region i's law there (it is then that law on region i). A split
    // region keeps its pieces' terms and counts as served.
    std::map<std::vector<int>, std::vector<int>> distinct;  // sorted set -> term as built
    std::set<std::vector<int>> kept;  // the pieces' terms, sorted
    for (std::size_t i = 0; i < N; ++i) {
        if (forced[i].empty()) {
            std::vector<int> key = term[i];
            std::sort(key.begin(), key.end());
            distinct.emplace(std::move(key), term[i]);
        }
        for (const std::vector<int>& t : forced[i]) {
            std::vector<int> key = t;
            std::sort(key.begin(), key.end());
            kept.insert(key);
            distinct.emplace(std::move(key), t);
        }
    }
    std::vector<std::vector<int>> cand;
    std::vector<char> taken;
    for (auto& kv : distinct) {
        cand.push_back(kv.second);
        taken.push_back(kept.count(kv.first) ? 1 : 0);
    }
    if (!opt.reduce_terms) {
        out.terms = cand;
    } else {
        std::vector<Bits> serves(cand.size(), make_bits(N));
        parallel(opt.threads, cand.size(), [&](std::size_t k) {
            for (std::size_t i = 0; i < N; ++i) {
                bool ok = true;
                for (int j : cand[k])
                    if (!test_bit(cls[i].above, static_cast<std::size_t>(j))) {
                        ok = false;
                        break;
                    }
                if (ok) set_bit(serves[k], i);
            }
        });
        Bits open = make_bits(N);
        for (std::size_t i = 0; i < N; ++i)
            if (forced[i].empty()) set_bit(open, i);
        for (std::size_t k = 0; k < cand.size(); ++k)
            if (taken[k]) {
                out.terms.push_back(cand[k]);
                for (std::size_t w = 0; w < open.size(); ++w) open[w] &= ~serves[k][w];
            }
        while (any(open)) {
            std::size_t best = cand.size(), best_n = 0;
            for (std::size_t k = 0; k < cand.size(); ++k) {
                if (taken[k]) continue;
                const std::size_t n = count_and(serves[k], open);
                // more regions served first, then the shorter term
                if (n > best_n || (n == best_n && n > 0 && best < cand.size() && cand[k].size() < cand[best].size()))
                    best = k, best_n = n;
            }
            if (best == cand.size()) throw NumericalError("lattice: a region is served by no term");
            taken[best] = 1;
            out.terms.push_back(cand[best]);
            for (std::size_t w = 0; w < open.size(); ++w) open[w] &= ~serves[best][w];
        }
    }
    st.terms = out.terms.size();
    st.entries = out.entries();
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = st;
    return out;
}

LatticeCheck check_lattice(const LatticePWA& lat, const FirstMovePartition& p, double tol, std::size_t samples,
                           std::uint64_t seed, double thin_radius) {
    return check_pwa([&](const Eigen::VectorXd& x) { return lat.eval(p.laws, x); }, p, tol, samples, seed,
                     thin_radius);
}

LatticeCheck check_pwa(const std::function<double(const Eigen::VectorXd&)>& u0, const FirstMovePartition& p,
                       double tol, std::size_t samples, std::uint64_t seed, double thin_radius) {
    LatticeCheck c;
    const lp::Bounds bounds = poly::lp_bounds(p.box.lo, p.box.hi);
    auto test = [&](const Eigen::VectorXd& theta, int region) {
        const LawRegion& r = p.regions[static_cast<std::size_t>(region)];
        const double want = p.laws[static_cast<std::size_t>(r.law)].at(theta);
        const double got = u0(theta);
        const double err = std::abs(got - want);
        ++c.points;
        if (r.radius <= thin_radius) {
            ++c.thin_points;
            if (!(err <= tol)) {
                ++c.thin_failures;
                if (c.thin_failed.size() < 100) c.thin_failed.emplace_back(theta, region);
            }
            c.thin_max_error = std::max(c.thin_max_error, err);
            return;
        }
        if (!(err <= tol)) ++c.failures;
        if (!(err <= c.max_error)) {
            c.max_error = err;
            c.worst_region = region;
            c.worst_theta = theta;
        }
    };
    for (std::size_t i = 0; i < p.regions.size(); ++i) {
        const LawRegion& r = p.regions[i];
        if (r.law == p.no_law()) continue;
        test(r.center, static_cast<int>(i));
        for (Eigen::Index f = 0; f < r.G.rows(); ++f) {
            Eigen::VectorXd x;
            if (poly::facet_centre(r.G, r.w, static_cast<int>(f), bounds, x) >= 0) test(x, static_cast<int>(i));
        }
    }
    for (const Eigen::VectorXd& x : random_points(p.box, samples, seed)) {
        int best = -1;
        for (std::size_t i = 0; i < p.regions.size(); ++i) {
            const LawRegion& r = p.regions[i];
            if (((r.G * x - r.w).array() <= 0).all() &&
                (best < 0 || r.radius > p.regions[static_cast<std::size_t>(best)].radius))
                best = static_cast<int>(i);
        }
        if (best >= 0 && p.regions[static_cast<std::size_t>(best)].law != p.no_law()) test(x, best);
    }
    return c;
}

LatticeBytes lattice_bytes(const LatticePWA& lat, std::size_t feasibility_rows, std::size_t real_bytes) {
    LatticeBytes b;
    const std::size_t d = static_cast<std::size_t>(lat.n_theta);
    const std::size_t index_bytes = lat.n_laws <= 65535 && lat.entries() <= 65535 ? 2 : 4;
    b.laws = lat.laws_used() * (2 * d + 1) * real_bytes;
    b.index = lat.entries() * index_bytes;
    b.offsets = (lat.terms.size() + 1) * index_bytes;
    b.feasibility = feasibility_rows * (d + 1) * real_bytes;
    b.box = 2 * d * real_bytes;
    return b;
}

WorstCase tree_worst_case(std::size_t depth, std::size_t d) {
    WorstCase w;
    w.plane_tests = depth;
    w.laws = 1;
    w.d = d;
    return w;
}

WorstCase lattice_worst_case(std::size_t facets, std::size_t laws, std::size_t terms, std::size_t entries,
                             std::size_t d) {
    WorstCase w;
    w.plane_tests = facets;
    w.laws = laws;
    w.comparisons = entries - terms + (terms > 0 ? terms - 1 : 0);
    w.d = d;
    return w;
}

OpCount lattice_ops(const LatticePWA& lat) {
    const WorstCase w = lattice_worst_case(0, lat.laws_used(), lat.terms.size(), lat.entries(), 0);
    return {w.laws, w.comparisons};
}

// ---- LOTBST ----

double Lotbst::eval(const std::vector<FirstMoveLaw>& laws, const Eigen::VectorXd& theta) const {
    int at = root;
    while (at >= 0) {
        const LotbstNode& n = nodes[static_cast<std::size_t>(at)];
        at = n.child[theta(n.axis) <= n.threshold ? 0 : 1];
    }
    const LotbstLeaf& leaf = leaves[static_cast<std::size_t>(-1 - at)];
    return leaf.lattice.eval(laws, theta);
}

namespace {

struct LotbstBuilder {
    const FirstMovePartition& p;
    const LotbstOptions& opt;
    lp::Bounds bounds;
    Lotbst out;
    LotbstStats st;

    // region r clipped to the cell, if thicker than the thin radius there
    bool clip(const LawRegion& r, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, LawRegion& c) const {
        const Eigen::Index m = r.G.rows(), d = r.G.cols();
        c.G.resize(m + 2 * d, d);
        c.w.resize(m + 2 * d);
        c.G << r.G, Eigen::MatrixXd::Identity(d, d), -Eigen::MatrixXd::Identity(d, d);
        c.w << r.w, hi, -lo;
        const double radius = poly::chebyshev(c.G, c.w, bounds, c.center);
        c.law = r.law;
        // radius stays the unclipped region's: a sliver of the partition bounds no term (its
        // law is still a candidate), a thick region's thin part in the cell does
        c.radius = r.radius;
        return radius > 1e-12;
    }

    // the local lattice of the clipped regions (laws renumbered), terms back in global indices
    LotbstLeaf leaf_of(const std::vector<LawRegion>& cell, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
        LotbstLeaf leaf;
        leaf.lo = lo;
        leaf.hi = hi;
        std::map<int, int> local;
        FirstMovePartition q;
        q.box.lo = lo;
        q.box.hi = hi;
        q.law_tol = p.law_tol;
        for (const LawRegion& r : cell) {
            const auto [it, fresh] = local.emplace(r.law, static_cast<int>(leaf.laws.size()));
            if (fresh) {
                leaf.laws.push_back(r.law);
                q.laws.push_back(p.laws[static_cast<std::size_t>(r.law)]);
            }
            LawRegion lr = r;
            lr.law = it->second;
            q.regions.push_back(std::move(lr));
        }
        LatticeOptions lo2 = opt.lattice;  // its thin_radius: thin parts bound no term
        lo2.threads = 1;
        LatticeStats ls;
        bool thick = false;
        for (const LawRegion& r : q.regions) thick = thick || r.radius > lo2.thin_radius;
        if (thick) {
            leaf.lattice = build_lattice(q, lo2, &ls);
            st.lps += ls.lps;
            st.uncertified += ls.uncertified;
            st.hit_fallbacks += ls.hit_fallbacks;
            st.worst_gap = std::max(st.worst_gap, ls.worst_gap);
        }
        leaf.entries = leaf.lattice.entries();
        for (auto& t : leaf.lattice.terms)
            for (int& j : t) j = leaf.laws[static_cast<std::size_t>(j)];
        leaf.lattice.n_laws = leaf.laws.size();
        return leaf;
    }

    static std::size_t leaf_ops(const LotbstLeaf& l) {
        const OpCount o = lattice_ops(l.lattice);
        return o.affine + o.comparisons;
    }

    int add_leaf(LotbstLeaf leaf) {
        out.leaves.push_back(std::move(leaf));
        return -static_cast<int>(out.leaves.size());  // -1 - index
    }

    int build(const std::vector<LawRegion>& cell, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, int depth) {
        out.depth = std::max(out.depth, depth);
        std::set<int> laws;
        for (const LawRegion& r : cell) laws.insert(r.law);
        if (laws.size() <= 1 || depth >= opt.max_depth || laws.size() <= opt.max_leaf_ops) {
            LotbstLeaf leaf = leaf_of(cell, lo, hi);
            const std::size_t ops = leaf_ops(leaf);
            if (laws.size() <= 1 || depth >= opt.max_depth || ops <= opt.max_leaf_ops) {
                if (ops > opt.max_leaf_ops) ++st.over_budget_leaves;
                return add_leaf(std::move(leaf));
            }
        }
        // the axis split (threshold the median of the clipped regions' centres, or the cell's
        // midpoint) that leaves the fewer regions in the larger child
        const Eigen::Index d = lo.size();
        // each clipped region's extent along each axis (rigorous LP bounds: outer, so a
        // region may be counted on a side it only nearly reaches)
        std::vector<Eigen::VectorXd> ext_lo(cell.size()), ext_hi(cell.size());
        for (std::size_t i = 0; i < cell.size(); ++i) {
            const LawRegion& r = cell[i];
            const std::vector<int> rows = poly::all_rows(r.G.rows());
            ext_lo[i].resize(d);
            ext_hi[i].resize(d);
            for (Eigen::Index k = 0; k < d; ++k) {
                Eigen::VectorXd e = Eigen::VectorXd::Zero(d);
                e(k) = 1;
                ext_hi[i](k) = lp::upper_bound(r.G, r.w, rows, e, bounds);
                ext_lo[i](k) = -lp::upper_bound(r.G, r.w, rows, -e, bounds);
            }
        }
        int best_axis = -1;
        double best_t = 0;
        std::size_t best_max = cell.size() + 1, best_sum = 0;
        for (Eigen::Index k = 0; k < d; ++k) {
            std::vector<double> c;
            for (const LawRegion& r : cell) c.push_back(r.center(k));
            std::nth_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(c.size() / 2), c.end());
            for (double t : {c[c.size() / 2], (lo(k) + hi(k)) / 2}) {
                if (!(t > lo(k) + 1e-9 * (hi(k) - lo(k)) && t < hi(k) - 1e-9 * (hi(k) - lo(k)))) continue;
                std::size_t nl = 0, nr = 0;
                for (std::size_t i = 0; i < cell.size(); ++i) {
                    nl += ext_lo[i](k) < t;
                    nr += ext_hi[i](k) > t;
                }
                const std::size_t mx = std::max(nl, nr), sum = nl + nr;
                if (mx < best_max || (mx == best_max && sum < best_sum)) {
                    best_max = mx;
                    best_sum = sum;
                    best_axis = static_cast<int>(k);
                    best_t = t;
                }
            }
        }
        if (best_axis < 0) {
            ++st.over_budget_leaves;
            return add_leaf(leaf_of(cell, lo, hi));
        }
        const int id = static_cast<int>(out.nodes.size());
        out.nodes.push_back({best_axis, best_t, {0, 0}});
        for (int side = 0; side < 2; ++side) {
            Eigen::VectorXd clo = lo, chi = hi;
            if (side == 0)
                chi(best_axis) = best_t;
            else
                clo(best_axis) = best_t;
            std::vector<LawRegion> sub;
            for (const LawRegion& r : cell) {
                LawRegion c;
                if (clip(r, clo, chi, c)) sub.push_back(std::move(c));
            }
            const int child = build(sub, clo, chi, depth + 1);
            out.nodes[static_cast<std::size_t>(id)].child[side] = child;
        }
        return id;
    }
};

}  // namespace

Lotbst build_lotbst(const FirstMovePartition& p, const LotbstOptions& opt, LotbstStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    LotbstBuilder b{p, opt, poly::lp_bounds(p.box.lo, p.box.hi), {}, {}};
    std::vector<LawRegion> cell;
    for (const LawRegion& r : p.regions) {
        if (r.law == p.no_law()) continue;
        LawRegion c;
        if (b.clip(r, p.box.lo, p.box.hi, c)) cell.push_back(std::move(c));
    }
    b.out.root = b.build(cell, p.box.lo, p.box.hi, 0);
    LotbstStats& st = b.st;
    st.nodes = b.out.nodes.size();
    st.leaves = b.out.leaves.size();
    st.depth = b.out.depth;
    for (const LotbstLeaf& l : b.out.leaves) {
        st.empty_leaves += l.lattice.terms.empty();
        st.law_refs += l.laws.size();
        st.terms += l.lattice.terms.size();
        st.entries += l.entries;
        const OpCount o = lattice_ops(l.lattice);
        st.max_leaf_affine = std::max(st.max_leaf_affine, o.affine);
        st.max_leaf_comparisons = std::max(st.max_leaf_comparisons, o.comparisons);
        st.max_leaf_ops = std::max(st.max_leaf_ops, o.affine + o.comparisons);
    }
    st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (stats) *stats = st;
    return std::move(b.out);
}

LotbstBytes lotbst_bytes(const Lotbst& t, std::size_t n_laws, int n_theta, std::size_t feasibility_rows) {
    LotbstBytes b;
    const std::size_t d = static_cast<std::size_t>(n_theta);
    std::set<int> used;
    for (const LotbstLeaf& l : t.leaves) used.insert(l.laws.begin(), l.laws.end());
    (void)n_laws;
    b.laws = used.size() * (2 * d + 1) * 4;
    b.nodes = t.nodes.size() * 9;
    b.leaves = t.leaves.size() * 8;
    for (const LotbstLeaf& l : t.leaves) {
        b.law_maps += l.laws.size() * 2;
        b.offsets += (l.lattice.terms.size() + 1) * (l.entries < 256 ? 1 : 2);
        b.index += l.entries * (l.laws.size() <= 256 ? 1 : 2);
    }
    b.feasibility = feasibility_rows * (d + 1) * 4;
    b.box = 2 * d * 4;
    return b;
}

OpCount lotbst_worst_ops(const Lotbst& t, std::size_t feasibility_rows) {
    OpCount worst;
    for (const LotbstLeaf& l : t.leaves) {
        const OpCount o = lattice_ops(l.lattice);
        if (o.affine + o.comparisons > worst.affine + worst.comparisons) worst = o;
    }
    worst.affine += feasibility_rows;
    worst.comparisons += feasibility_rows + static_cast<std::size_t>(t.depth);
    return worst;
}

}  // namespace empcc
