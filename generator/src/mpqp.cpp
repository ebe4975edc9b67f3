#include "empcc/mpqp.hpp"

#include "empcc/dual_qp.hpp"
#include "empcc/error.hpp"
#include "fnv_hash.hpp"
#include "lp.hpp"
#include "polytope.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <deque>
#include <limits>
#include <mutex>
#include <random>
#include <thread>
#include <unordered_map>
#include <unordered_set>

namespace empcc {

namespace {

using ActiveSet = std::vector<std::uint16_t>;

struct ActiveSetHash {
    std::size_t operator()(const ActiveSet& a) const {
        Fnv1a f;
        for (auto r : a) f.add(r);
        return static_cast<std::size_t>(f.h);
    }
};

constexpr double same_hyperplane_tol = 1e-9;  // unit normals and offsets closer than this coincide
constexpr double rank_tol = 1e-10;            // relative pivot below which active rows are dependent

// Products of H^{-1} needed by every KKT solve, computed once for the mpQP.
struct KktData {
    const MpQP& qp;
    Eigen::MatrixXd HinvAt;  // H^{-1} A'          n x m
    Eigen::MatrixXd AHinvAt; // A H^{-1} A'        m x m
    Eigen::MatrixXd HinvF;   // H^{-1} F           n x d
    Eigen::VectorXd Hinvf;   // H^{-1} f
    Eigen::MatrixXd AHinvF;  // A H^{-1} F         m x d
    Eigen::VectorXd AHinvf;  // A H^{-1} f

    explicit KktData(const MpQP& q) : qp(q) {
        const Eigen::LLT<Eigen::MatrixXd> llt(q.H);
        if (llt.info() != Eigen::Success) throw NumericalError("mpQP: H is not positive definite");
        HinvAt = llt.solve(q.A.transpose());
        AHinvAt = q.A * HinvAt;
        HinvF = llt.solve(q.F);
        Hinvf = llt.solve(q.f);
        AHinvF = q.A * HinvF;
        AHinvf = q.A * Hinvf;
    }
};

// KKT of active set W: lambda = L theta + l with L = -S_W^{-1}(A_W H^-1 F + S_W),
// l = -S_W^{-1}(A_W H^-1 f + b_W), S_W = A_W H^-1 A_W'; U = -H^-1(f + F theta + A_W' lambda).
// Returns false if the rows of W are (numerically) dependent.
bool kkt_law(const KktData& kd, const ActiveSet& W, AffineLaw& law) {
    const MpQP& qp = kd.qp;
    const Eigen::Index k = static_cast<Eigen::Index>(W.size()), d = qp.n_params();
    Eigen::MatrixXd SW(k, k), rhsL(k, d);
    Eigen::VectorXd rhsl(k);
    for (Eigen::Index i = 0; i < k; ++i) {
        for (Eigen::Index j = 0; j < k; ++j) SW(i, j) = kd.AHinvAt(W[i], W[j]);
        rhsL.row(i) = kd.AHinvF.row(W[i]) + qp.S.row(W[i]);
        rhsl(i) = kd.AHinvf(W[i]) + qp.b(W[i]);
    }
    if (k > 0) {
        const Eigen::LLT<Eigen::MatrixXd> llt(SW);
        if (llt.info() != Eigen::Success) return false;
        const Eigen::VectorXd piv = Eigen::MatrixXd(llt.matrixL()).diagonal();
        if (piv.minCoeff() < std::sqrt(rank_tol) * piv.maxCoeff()) return false;
        law.L = -llt.solve(rhsL);
        law.l = -llt.solve(rhsl);
    } else {
        law.L.resize(0, d);
        law.l.resize(0);
    }
    Eigen::MatrixXd HinvAtW(qp.n_vars(), k);
    for (Eigen::Index i = 0; i < k; ++i) HinvAtW.col(i) = kd.HinvAt.col(W[i]);
    law.K = -(kd.HinvF + HinvAtW * law.L);
    law.k = -(kd.Hinvf + HinvAtW * law.l);
    return true;
}

// Candidate H-representation of the critical region of W (unit rows), before redundancy
// removal: inactive rows stay feasible, multipliers stay >= 0, theta stays in the box.
struct Candidate {
    Eigen::MatrixXd G;
    Eigen::VectorXd w;
    std::vector<FacetSource> source;
    bool empty = false;  // a row with zero normal and negative offset
};

Candidate candidate_rows(const KktData& kd, const ActiveSet& W, const AffineLaw& law) {
    const MpQP& qp = kd.qp;
    const Eigen::Index m = qp.n_rows(), d = qp.n_params(), k = static_cast<Eigen::Index>(W.size());
    Eigen::MatrixXd AHinvAtW(m, k);
    for (Eigen::Index i = 0; i < k; ++i) AHinvAtW.col(i) = kd.AHinvAt.col(W[i]);
    // A K - S and b - A k for every row of A.
    const Eigen::MatrixXd P = -(kd.AHinvF + AHinvAtW * law.L) - qp.S;
    const Eigen::VectorXd p = qp.b + kd.AHinvf + AHinvAtW * law.l;

    Candidate c;
    c.G.resize(m + 2 * d, d);  // inactive rows + multipliers = m, plus the box
    c.w.resize(c.G.rows());
    Eigen::Index n = 0;
    auto add = [&](const Eigen::RowVectorXd& g, double w, FacetSource s) {
        const double norm = g.norm();
        if (norm < 1e-14 * (1 + std::abs(w))) {  // 0 theta <= w: always or never true
            if (w < -1e-12) c.empty = true;
            return;
        }
        c.G.row(n) = g / norm;
        c.w(n) = w / norm;
        c.source.push_back(s);
        ++n;
    };
    std::size_t next_active = 0;
    for (Eigen::Index r = 0; r < m; ++r) {
        if (next_active < W.size() && W[next_active] == r) {
            ++next_active;
            continue;
        }
        add(P.row(r), p(r), {FacetSource::Primal, static_cast<std::uint16_t>(r)});
    }
    for (Eigen::Index j = 0; j < k; ++j) add(-law.L.row(j), law.l(j), {FacetSource::Dual, static_cast<std::uint16_t>(j)});
    for (Eigen::Index i = 0; i < d; ++i) {
        Eigen::RowVectorXd e = Eigen::RowVectorXd::Zero(d);
        e(i) = 1;
        add(e, qp.theta_box.hi(i), {FacetSource::Box, static_cast<std::uint16_t>(2 * i + 1)});
        add(-e, -qp.theta_box.lo(i), {FacetSource::Box, static_cast<std::uint16_t>(2 * i)});
    }
    c.G.conservativeResize(n, d);
    c.w.conservativeResize(n);
    return c;
}

// Law, candidate rows, Chebyshev ball and facets of W; false if W gives no full-dimensional
// region (dependent rows, empty, or thinner than min_radius).
bool region_of(const KktData& kd, const ActiveSet& W, double min_radius, CriticalRegion& reg) {
    if (static_cast<int>(W.size()) > kd.qp.n_vars()) return false;
    AffineLaw law;
    if (!kkt_law(kd, W, law)) return false;
    const Candidate c = candidate_rows(kd, W, law);
    if (c.empty) return false;
    const lp::Bounds box{kd.qp.theta_box.lo, kd.qp.theta_box.hi};
    reg.radius = poly::chebyshev(c.G, c.w, box, reg.center);
    if (reg.radius <= min_radius) return false;
    const std::vector<int> facets = poly::facets(c.G, c.w, box, reg.center);
    reg.active = W;
    reg.G.resize(static_cast<Eigen::Index>(facets.size()), c.G.cols());
    reg.w.resize(reg.G.rows());
    reg.source.clear();
    for (std::size_t i = 0; i < facets.size(); ++i) {
        reg.G.row(static_cast<Eigen::Index>(i)) = c.G.row(facets[i]);
        reg.w(static_cast<Eigen::Index>(i)) = c.w(facets[i]);
        reg.source.push_back(c.source[facets[i]]);
    }
    reg.K0 = law.K.row(0);
    reg.k0 = law.k(0);
    return true;
}

}  // namespace

struct LawSolver::Data {
    KktData kd;
};

LawSolver::LawSolver(const MpQP& qp) : data_(std::make_unique<Data>(Data{KktData(qp)})) {}
LawSolver::~LawSolver() = default;

AffineLaw LawSolver::operator()(const std::vector<std::uint16_t>& active) const {
    AffineLaw law;
    if (!kkt_law(data_->kd, active, law)) throw NumericalError("affine law: the active rows are linearly dependent");
    return law;
}

AffineLaw affine_law(const MpQP& qp, const std::vector<std::uint16_t>& active) { return LawSolver(qp)(active); }

// ---- exploration ----

namespace {

// A working set to examine, and the facet of the region it was reached from (if any): the
// new region must lie across that facet, or the QP across it is solved instead.
struct Task {
    ActiveSet W;
    bool has_parent = false;
    Eigen::MatrixXd parent_G;  // parent region's facets
    Eigen::VectorXd parent_w;
    int parent_facet = -1;
    int attempt = 0;           // fallback step size index
};

constexpr double fallback_steps[] = {1e-6, 1e-8, 1e-10};  // theta units, across the facet

class Explorer {
public:
    Explorer(const MpQP& qp, const MpqpOptions& opt) : qp_(qp), opt_(opt), kd_(qp), dual_(qp.H, qp.A) {}

    Partition run() {
        const auto t0 = std::chrono::steady_clock::now();
        seed();
        std::vector<std::thread> pool;
        for (int i = 0; i < std::max(1, opt_.threads); ++i) pool.emplace_back([this] { work(); });
        for (auto& t : pool) t.join();
        if (error_) std::rethrow_exception(error_);
        std::sort(out_.regions.begin(), out_.regions.end(),
                  [](const CriticalRegion& a, const CriticalRegion& b) { return a.active < b.active; });
        drop_duplicates();
        out_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return std::move(out_);
    }

private:
    // Starting points: the box centre and a fixed pseudo-random sample.
    void seed() {
        const Eigen::VectorXd lo = qp_.theta_box.lo, hi = qp_.theta_box.hi;
        std::mt19937_64 rng(opt_.seed);
        std::uniform_real_distribution<double> u(0, 1);
        for (int s = 0; s <= opt_.seeds; ++s) {
            Eigen::VectorXd th = (lo + hi) / 2;
            if (s > 0)
                for (Eigen::Index i = 0; i < th.size(); ++i) th(i) = lo(i) + u(rng) * (hi(i) - lo(i));
            const DualQP::Result r = dual_.solve(qp_.f + qp_.F * th, qp_.b + qp_.S * th);
            if (!r.feasible) continue;
            Task t;
            t.W.assign(r.working.begin(), r.working.end());
            push(std::move(t));
        }
    }

    // Queues a task unless its working set was seen before.
    void push(Task t) {
        std::lock_guard<std::mutex> lk(mu_);
        if (!seen_.insert(t.W).second) return;
        queue_.push_back(std::move(t));
        cv_.notify_one();
    }

    void work() {
        while (true) {
            Task t;
            {
                std::unique_lock<std::mutex> lk(mu_);
                cv_.wait(lk, [&] { return !queue_.empty() || busy_ == 0 || error_; });
                if (error_ || (queue_.empty() && busy_ == 0)) {
                    cv_.notify_all();
                    return;
                }
                t = std::move(queue_.front());
                queue_.pop_front();
                ++busy_;
            }
            try {
                process(t);
            } catch (...) {
                std::lock_guard<std::mutex> lk(mu_);
                if (!error_) error_ = std::current_exception();
            }
            std::lock_guard<std::mutex> lk(mu_);
            --busy_;
            report_progress();
            cv_.notify_all();
        }
    }

    void report_progress() {  // with mu_ held
        if (!opt_.progress) return;
        const auto now = std::chrono::steady_clock::now();
        if (now - last_report_ < std::chrono::milliseconds(500)) return;
        last_report_ = now;
        opt_.progress(out_.regions.size(), queue_.size(),
                      std::chrono::duration<double>(now - start_).count());
    }

    void process(const Task& t) {
        CriticalRegion reg;
        if (!build_region(t.W, reg)) {
            if (t.has_parent) fallback(t);
            std::lock_guard<std::mutex> lk(mu_);
            ++out_.rejected_candidates;
            return;
        }
        if (t.has_parent && !lies_across(reg, t)) fallback(t);
        for (int f = 0; f < reg.G.rows(); ++f) explore_facet(reg, f);
        store(std::move(reg));
    }

    bool build_region(const ActiveSet& W, CriticalRegion& reg) const { return region_of(kd_, W, opt_.min_radius, reg); }

    void store(CriticalRegion&& reg) {
        std::lock_guard<std::mutex> lk(mu_);
        if (out_.regions.size() >= opt_.max_regions)
            throw NumericalError("mpQP: more than " + std::to_string(opt_.max_regions) + " regions");
        out_.regions.push_back(std::move(reg));
    }

    // Under LICQ failure several independent subsets of one degenerate active set describe
    // regions with the same law, which may coincide or overlap. The optimiser is unique, so
    // full-dimensional regions can only overlap when their full laws are equal: regions are
    // grouped by the rounded law (law_quantum_), and in active-set order (independent of the
    // threads' timing) a region contained in an earlier one of its group is dropped; a partial
    // overlap is kept (both parts are needed) and counted.
    void drop_duplicates() {
        const LawSolver laws(qp_);
        std::unordered_multimap<std::uint64_t, std::size_t> by_law;
        std::vector<CriticalRegion> kept;
        for (CriticalRegion& reg : out_.regions) {
            const std::uint64_t key = law_key(laws(reg.active));
            auto [lo, hi] = by_law.equal_range(key);
            bool contained = false;
            for (auto it = lo; it != hi && !contained; ++it) {
                const CriticalRegion& other = kept[it->second];
                contained = is_subset(reg, other);
                if (!contained && overlap(reg, other)) ++out_.overlapping_regions;
            }
            if (contained) {
                ++out_.duplicate_regions;
                continue;
            }
            by_law.emplace(key, kept.size());
            kept.push_back(std::move(reg));
        }
        out_.regions = std::move(kept);
    }

    // a within b: no facet of b is exceeded over a.
    bool is_subset(const CriticalRegion& a, const CriticalRegion& b) const {
        const std::vector<int> rows = poly::all_rows(a.G.rows());
        for (Eigen::Index k = 0; k < b.G.rows(); ++k) {
            const lp::Result r = lp::maximize(a.G, a.w, rows, b.G.row(k).transpose(), box_);
            if (r.status != lp::Status::Optimal || r.value > b.w(k) + 1e-9) return false;
        }
        return true;
    }

    bool overlap(const CriticalRegion& a, const CriticalRegion& b) const {
        Eigen::MatrixXd G(a.G.rows() + b.G.rows(), a.G.cols());
        Eigen::VectorXd w(G.rows()), c;
        G << a.G, b.G;
        w << a.w, b.w;
        return poly::chebyshev(G, w, box_, c) > opt_.min_radius;
    }

    std::uint64_t law_key(const AffineLaw& law) const {
        Fnv1a f;  // over the rounded law
        for (Eigen::Index i = 0; i < law.K.size(); ++i)
            f.add(static_cast<std::uint64_t>(std::llround(law.K.data()[i] / law_quantum_)));
        for (Eigen::Index i = 0; i < law.k.size(); ++i) f.add(static_cast<std::uint64_t>(std::llround(law.k(i) / law_quantum_)));
        return f.h;
    }

    // The region must have a facet on the parent's facet hyperplane, facing the other way.
    static bool lies_across(const CriticalRegion& reg, const Task& t) {
        const Eigen::RowVectorXd g = t.parent_G.row(t.parent_facet);
        const double w = t.parent_w(t.parent_facet);
        for (Eigen::Index i = 0; i < reg.G.rows(); ++i)
            if ((reg.G.row(i) + g).cwiseAbs().maxCoeff() < same_hyperplane_tol &&
                std::abs(reg.w(i) + w) < same_hyperplane_tol)
                return true;
        return false;
    }

    // Neighbour across facet f by the adjacency rule (add the primal row, drop the
    // multiplier), or by a QP solve across the facet where the rule does not apply.
    void explore_facet(const CriticalRegion& reg, int f) {
        const FacetSource s = reg.source[f];
        if (s.kind == FacetSource::Box) return;
        Task t;
        t.has_parent = true;
        t.parent_G = reg.G;
        t.parent_w = reg.w;
        t.parent_facet = f;
        const bool unique = !shares_hyperplane(reg, f);
        if (s.kind == FacetSource::Dual && unique) {
            t.W = reg.active;
            t.W.erase(t.W.begin() + s.index);
            push(std::move(t));
        } else if (s.kind == FacetSource::Primal && unique && static_cast<int>(reg.active.size()) < qp_.n_vars()) {
            t.W = reg.active;
            t.W.insert(std::lower_bound(t.W.begin(), t.W.end(), s.index), s.index);
            push(std::move(t));
        } else {
            fallback(t);
        }
    }

    // Another facet of the region on the same hyperplane makes the rule ambiguous.
    static bool shares_hyperplane(const CriticalRegion& reg, int f) {
        for (Eigen::Index i = 0; i < reg.G.rows(); ++i)
            if (i != f && (reg.G.row(i) - reg.G.row(f)).cwiseAbs().maxCoeff() < same_hyperplane_tol &&
                std::abs(reg.w(i) - reg.w(f)) < same_hyperplane_tol)
                return true;
        return false;
    }

    // Solve the QP a small step across the centre of the parent's facet.
    void fallback(const Task& t) {
        if (t.attempt >= static_cast<int>(std::size(fallback_steps))) {
            std::lock_guard<std::mutex> lk(mu_);
            ++out_.unresolved_facets;
            return;
        }
        Eigen::VectorXd point;
        if (poly::facet_centre(t.parent_G, t.parent_w, t.parent_facet, box_, point) <= opt_.min_radius) return;  // lower-dimensional
        const Eigen::VectorXd th = point + fallback_steps[t.attempt] * t.parent_G.row(t.parent_facet).transpose();
        {
            std::lock_guard<std::mutex> lk(mu_);
            ++out_.fallback_solves;
        }
        const DualQP::Result r = dual_.solve(qp_.f + qp_.F * th, qp_.b + qp_.S * th);
        if (!r.feasible) {
            std::lock_guard<std::mutex> lk(mu_);
            ++out_.infeasible_facets;
            return;
        }
        Task next = t;
        next.W.assign(r.working.begin(), r.working.end());
        next.attempt = t.attempt + 1;
        push(std::move(next));
    }

    const MpQP& qp_;
    const MpqpOptions& opt_;
    const KktData kd_;
    const DualQP dual_;
    const lp::Bounds box_{qp_.theta_box.lo, qp_.theta_box.hi};

    std::mutex mu_;
    std::condition_variable cv_;
    std::deque<Task> queue_;
    std::unordered_set<ActiveSet, ActiveSetHash> seen_;
    const double law_quantum_ = 1e-6;
    int busy_ = 0;
    std::exception_ptr error_;
    Partition out_;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_report_ = start_;
};

}  // namespace

Partition solve_mpqp(const MpQP& qp, const MpqpOptions& options) { return Explorer(qp, options).run(); }

std::optional<CriticalRegion> critical_region(const MpQP& qp, const std::vector<std::uint16_t>& active,
                                              double min_radius) {
    CriticalRegion reg;
    if (!region_of(KktData(qp), active, min_radius, reg)) return std::nullopt;
    return reg;
}

bool contains(const CriticalRegion& region, const Eigen::VectorXd& theta, double tol) {
    return ((region.G * theta - region.w).array() <= tol).all();
}

int locate(const Partition& partition, const Eigen::VectorXd& theta, double tol) {
    for (std::size_t i = 0; i < partition.regions.size(); ++i) {
        const CriticalRegion& r = partition.regions[i];
        if (contains(r, theta, tol)) return static_cast<int>(i);
    }
    return -1;
}

}  // namespace empcc
