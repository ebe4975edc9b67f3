#include "engine/mpqp.hpp"

#include "numerics/dual_qp.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "engine/kkt.hpp"
#include "numerics/lp.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <deque>
#include <mutex>
#include <random>
#include <thread>
#include <unordered_map>

namespace empcc {

namespace {

using kkt::ActiveSet;

constexpr double same_hyperplane_tol = 1e-9;  // unit normals and offsets closer than this coincide

// The KKT solves, all in 50 digits (kkt_precise.cpp). Measured on the crane (c = 3, 5): with
// double trusted down to Cholesky pivot ratios of 1e-3, then 1e-2, facet rows were off by up
// to ~1e-9, enough for neighbours' twin facets to disagree and for the QP across a facet to
// land on the wrong side of it; in 50 digits the exploration took no longer at c = 5.
struct KktData {
    const MpQP& qp;
    kkt::PreciseKkt precise;
    lp::Bounds box;  // variable bounds of the region LPs
    explicit KktData(const MpQP& q) : qp(q), precise(q), box(poly::lp_bounds(q.theta_box.lo, q.theta_box.hi)) {}

    // Law of W, and the candidate rows of its region if rows is given; false if W's rows are
    // dependent.
    bool solve(const ActiveSet& W, AffineLaw& law, kkt::Candidate* rows) const { return precise.solve(W, law, rows); }
};

// Law, candidate rows, Chebyshev ball and facets of W; false if W gives no full-dimensional
// region (dependent rows, empty, or thinner than min_radius).
bool region_of(const KktData& kd, const ActiveSet& W, double min_radius, CriticalRegion& reg) {
    if (static_cast<int>(W.size()) > kd.qp.n_vars()) return false;
    AffineLaw law;
    kkt::Candidate c;
    if (!kd.solve(W, law, &c) || c.empty) return false;
    reg.radius = poly::chebyshev(c.G, c.w, kd.box, reg.center);
    if (reg.radius <= min_radius) return false;
    const std::vector<int> facets = poly::facets(c.G, c.w, kd.box, reg.center);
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
    explicit Data(const MpQP& q) : kd(q) {}
};

LawSolver::LawSolver(const MpQP& qp) : data_(std::make_unique<Data>(qp)) {}
LawSolver::~LawSolver() = default;

AffineLaw LawSolver::operator()(const std::vector<std::uint16_t>& active) const {
    AffineLaw law;
    if (!data_->kd.solve(active, law, nullptr)) throw NumericalError("affine law: the active rows are linearly dependent");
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
    ActiveSet parent_active;
    int parent_facet = -1;
    int attempt = 0;           // fallback step size index
    Eigen::VectorXd probe;     // the point across the facet W is optimal at (fallback tasks)
    bool verify = false;       // W was reached before: only check that its region lies across
};

constexpr double fallback_steps[] = {1e-6, 1e-8, 1e-9, 1e-10};  // theta units, across the facet

class Explorer {
public:
    Explorer(const MpQP& qp, const QpOracle& oracle, const MpqpOptions& opt)
        : qp_(qp), oracle_(oracle), opt_(opt), kd_(qp), dual_(qp.H, qp.A) {}

    // Exploration from the box centre and random points.
    Partition run() { return run_from([this] { seed(); }); }

    // Exploration continued from a partition, starting at the given active sets.
    Partition resume(Partition base, const std::vector<ActiveSet>& seeds) {
        const double before = base.seconds;
        out_ = std::move(base);
        out_.frontier = 0;
        for (std::size_t i = 0; i < out_.regions.size(); ++i) state_.emplace(out_.regions[i].active, static_cast<int>(i));
        Partition p = run_from([&] {
            for (const ActiveSet& W : seeds) {
                Task t;
                t.W = W;
                push(std::move(t));
            }
        });
        p.seconds += before;
        return p;
    }

private:
    template <class Seed>
    Partition run_from(const Seed& seed_tasks) {
        const auto t0 = std::chrono::steady_clock::now();
        seed_tasks();
        std::vector<std::thread> pool;
        for (int i = 0; i < std::max(1, opt_.threads); ++i) pool.emplace_back([this] { work(); });
        for (auto& t : pool) t.join();
        if (error_) std::rethrow_exception(error_);
        std::sort(out_.regions.begin(), out_.regions.end(),
                  [](const CriticalRegion& a, const CriticalRegion& b) { return a.active < b.active; });
        drop_duplicates();
        out_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        out_.tolerances = opt_.tol;
        std::sort(out_.unresolved.begin(), out_.unresolved.end(),
                  [](const UnresolvedFacet& a, const UnresolvedFacet& b) {
                      return std::lexicographical_compare(a.point.data(), a.point.data() + a.point.size(), b.point.data(),
                                                          b.point.data() + b.point.size());
                  });
        return std::move(out_);
    }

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

    // Queues a task; a working set seen before is not built again, but when it was reached
    // across a facet its region must still be checked to lie across (else a thin region in
    // between would be lost: the QP across a facet lands on a known region).
    void push(Task t) {
        std::lock_guard<std::mutex> lk(mu_);
        t.verify = !state_.emplace(t.W, pending).second;
        if (t.verify && !t.has_parent) return;
        queue_.push_back(std::move(t));
        cv_.notify_one();
    }

    void work() {
        while (true) {
            Task t;
            {
                std::unique_lock<std::mutex> lk(mu_);
                cv_.wait(lk, [&] { return !queue_.empty() || busy_ == 0 || error_ || out_.frontier > 0; });
                if (!out_.frontier && opt_.time_limit > 0 && !queue_.empty() &&
                    std::chrono::steady_clock::now() - start_ > std::chrono::duration<double>(opt_.time_limit))
                    out_.frontier = queue_.size();
                if (error_ || out_.frontier > 0 || (queue_.empty() && busy_ == 0)) {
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
        if (t.verify) return verify(t);
        CriticalRegion reg;
        if (!build_region(t.W, reg)) {
            {
                std::lock_guard<std::mutex> lk(mu_);
                state_[t.W] = rejected;
                ++out_.rejected_candidates;
                release_waiting(t.W);
            }
            if (t.has_parent) fallback(t);
            return;
        }
        if (t.has_parent && !borders(reg, t)) fallback(t);
        for (int f = 0; f < reg.G.rows(); ++f) explore_facet(reg, f);
        store(std::move(reg));
    }

    void verify(const Task& t) {
        int state = pending;
        bool across = false;
        {
            std::lock_guard<std::mutex> lk(mu_);
            state = state_.at(t.W);
            if (state == pending) {  // still being built: checked when it is done
                waiting_[t.W].push_back(t);
                return;
            }
            across = state >= 0 && borders(out_.regions[static_cast<std::size_t>(state)], t);
        }
        if (!across) fallback(t);
    }

    // theta lies in the critical region of W: every candidate row holds (no LP needed).
    bool optimal_at(const ActiveSet& W, const Eigen::VectorXd& th) const {
        if (static_cast<int>(W.size()) > qp_.n_vars()) return false;
        AffineLaw law;
        kkt::Candidate c;
        return kd_.solve(W, law, &c) && !c.empty && ((c.G * th - c.w).array() <= 0).all();
    }

    bool build_region(const ActiveSet& W, CriticalRegion& reg) const { return region_of(kd_, W, opt_.tol.min_radius, reg); }

    void store(CriticalRegion&& reg) {
        std::lock_guard<std::mutex> lk(mu_);
        if (out_.regions.size() >= opt_.max_regions)
            throw NumericalError("mpQP: more than " + std::to_string(opt_.max_regions) + " regions");
        state_[reg.active] = static_cast<int>(out_.regions.size());
        const ActiveSet W = reg.active;
        out_.regions.push_back(std::move(reg));
        release_waiting(W);
    }

    // Tasks that waited for W to be built go back to the queue (with mu_ held).
    void release_waiting(const ActiveSet& W) {
        const auto it = waiting_.find(W);
        if (it == waiting_.end()) return;
        for (Task& t : it->second) queue_.push_back(std::move(t));
        waiting_.erase(it);
        cv_.notify_all();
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
            const lp::Result r = lp::maximize(a.G, a.w, rows, b.G.row(k).transpose(), kd_.box);
            if (r.status != lp::Status::Optimal || r.value > b.w(k) + 1e-9) return false;
        }
        return true;
    }

    bool overlap(const CriticalRegion& a, const CriticalRegion& b) const {
        Eigen::MatrixXd G(a.G.rows() + b.G.rows(), a.G.cols());
        Eigen::VectorXd w(G.rows()), c;
        G << a.G, b.G;
        w << a.w, b.w;
        return poly::chebyshev(G, w, kd_.box, c) > opt_.tol.min_radius;
    }

    std::uint64_t law_key(const AffineLaw& law) const {
        Fnv1a f;  // over the rounded law
        for (Eigen::Index i = 0; i < law.K.size(); ++i)
            f.add(static_cast<std::uint64_t>(std::llround(law.K.data()[i] / law_quantum_)));
        for (Eigen::Index i = 0; i < law.k.size(); ++i) f.add(static_cast<std::uint64_t>(std::llround(law.k(i) / law_quantum_)));
        return f.h;
    }

    // The region must have a facet on the parent's facet hyperplane, facing the other way.
    // After the last (exact) step it is enough that the region contains the point the QP was
    // solved at, or that this point is still optimal for the parent's own active set (its
    // computed facet falls short of the true one by more than the step: double-precision
    // rows are accurate to ~1e-10): anything missed between is thinner than the previous
    // step at the facet centre.
    static bool borders(const CriticalRegion& reg, const Task& t) {
        if (t.attempt == static_cast<int>(std::size(fallback_steps)) &&
            (t.W == t.parent_active || contains(reg, t.probe, 1e-12)))
            return true;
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
        t.parent_active = reg.active;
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
        Eigen::VectorXd point;
        if (poly::facet_centre(t.parent_G, t.parent_w, t.parent_facet, kd_.box, point) <= opt_.tol.min_radius) return;  // lower-dimensional
        if (t.attempt >= static_cast<int>(std::size(fallback_steps))) {
            std::lock_guard<std::mutex> lk(mu_);
            out_.unresolved.push_back({t.parent_active, point, t.parent_G.row(t.parent_facet).transpose()});
            return;
        }
        const Eigen::VectorXd th = point + fallback_steps[t.attempt] * t.parent_G.row(t.parent_facet).transpose();
        {
            std::lock_guard<std::mutex> lk(mu_);
            ++out_.fallback_solves;
        }
        Task next = t;
        next.attempt = t.attempt + 1;
        next.probe = th;
        if (!optimal_active_set(th, t.attempt > 0, next.W)) {
            std::lock_guard<std::mutex> lk(mu_);
            ++out_.infeasible_facets;
            return;
        }
        push(std::move(next));
    }

    // The optimal active set at theta, false if the QP is infeasible there. Within 1e-8 of a
    // facet the double-precision QP misidentifies it (the thin slabs' rows are nearly
    // parallel: their multipliers grow by 1e9 per theta unit), so at small steps its answer
    // is accepted only if theta satisfies every row of that set's critical region (KKT in 50
    // digits: then the set is optimal there), else the exact QP (reference_qp) decides: the
    // rows with positive exact multipliers.
    bool optimal_active_set(const Eigen::VectorXd& th, bool exact, ActiveSet& W) const {
        W.clear();
        const DualQP::Result r = dual_.solve(qp_.f + qp_.F * th, qp_.b + qp_.S * th);
        W.assign(r.working.begin(), r.working.end());
        if (!exact) return r.feasible;
        if (r.feasible && optimal_at(W, th)) return true;
        W.clear();
        const QpOutcome s = oracle_.solve(qp_, th);
        if (s.status == QpStatus::Infeasible) return false;
        if (!s.optimal()) throw NumericalError("mpQP: the exact QP across a facet failed: " + s.message);
        W = s.solution.optimal_active_set();
        return true;
    }

    const MpQP& qp_;
    const QpOracle& oracle_;
    const MpqpOptions& opt_;
    const KktData kd_;
    const DualQP dual_;

    std::mutex mu_;
    std::condition_variable cv_;
    std::deque<Task> queue_;
    // Working set -> index of its region in out_.regions, or pending / rejected.
    static constexpr int pending = -2, rejected = -1;
    std::unordered_map<ActiveSet, int, ActiveSetHash> state_;
    std::unordered_map<ActiveSet, std::vector<Task>, ActiveSetHash> waiting_;  // verify tasks of pending sets
    const double law_quantum_ = 1e-6;
    int busy_ = 0;
    std::exception_ptr error_;
    Partition out_;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now(), last_report_ = start_;
};

}  // namespace

Partition solve_mpqp(const MpQP& qp, const QpOracle& oracle, const MpqpOptions& options) {
    return Explorer(qp, oracle, options).run();
}

Partition extend_mpqp(const MpQP& qp, const QpOracle& oracle, Partition base, const std::vector<std::vector<std::uint16_t>>& seeds,
                      const MpqpOptions& options) {
    return Explorer(qp, oracle, options).resume(std::move(base), seeds);
}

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
