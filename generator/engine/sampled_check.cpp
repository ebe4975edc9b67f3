// The summary of a partition and its sampled check against the reference QP (sampled_check.hpp).
#include "engine/sampled_check.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/parallel.hpp"
#include "core/text.hpp"
#include "numerics/dual_qp.hpp"
#include "numerics/lp.hpp"
#include "numerics/polytope.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>
#include <unordered_map>

namespace empcc {

namespace {

template <class Rows>
std::uint64_t key_of(const Rows& W) {
    Fnv1a f;
    for (auto r : W) f.add(static_cast<std::uint64_t>(r));
    return f.h;
}

// Step of the grid first-move laws are compared on: law_identity relative to the largest
// |k0| or |K0| entry.
double first_move_grid(const Partition& part) {
    double scale = 0;
    for (const auto& r : part.regions) scale = std::max({scale, std::abs(r.k0), r.K0.cwiseAbs().maxCoeff()});
    return part.tolerances.law_identity * std::max(scale, 1.0);
}

// (K0, k0) on the grid of step tol.
std::vector<long long> first_move_cell(const CriticalRegion& r, double tol) {
    std::vector<long long> law;
    for (Eigen::Index i = 0; i < r.K0.size(); ++i) law.push_back(std::llround(r.K0(i) / tol));
    law.push_back(std::llround(r.k0 / tol));
    return law;
}

// Finds the region of a sample: among the regions of the engine's active set at theta first
// (by hash, confirmed geometrically), among all where that fails.
class SampleLocator {
  public:
    SampleLocator(const MpQP& qp, const Partition& part, double locate_tol)
        : qp_(qp), part_(part), tol_(locate_tol), dual_(qp.H, qp.A) {
        for (std::size_t i = 0; i < part.regions.size(); ++i) by_active_.emplace(key_of(part.regions[i].active), i);
    }

    // The fast QP at theta (dual active set, double).
    DualQP::Result fast(const Eigen::VectorXd& th) const { return dual_.solve(qp_.f + qp_.F * th, qp_.b + qp_.S * th); }

    // Index of a region containing theta (all rows within locate_tol), or -1, the regions of
    // the fast QP's working set g tried first; scanned: that guess failed.
    int locate(const Eigen::VectorXd& th, const DualQP::Result& g, bool& scanned) const {
        int found = -1;
        auto [lo, hi] = by_active_.equal_range(key_of(g.working));
        for (auto it = lo; it != hi && found < 0; ++it)
            if (contains(part_.regions[it->second], th, tol_)) found = static_cast<int>(it->second);
        scanned = found < 0;
        for (std::size_t i = 0; i < part_.regions.size() && found < 0; ++i)
            if (contains(part_.regions[i], th, tol_)) found = static_cast<int>(i);
        return found;
    }

  private:
    const MpQP& qp_;
    const Partition& part_;
    const double tol_;
    const DualQP dual_;
    std::unordered_multimap<std::uint64_t, std::size_t> by_active_;
};

// The regions' laws U = K theta + k, each solved from its active set once, when first needed.
class RegionLaws {
  public:
    RegionLaws(const MpQP& qp, const Partition& part) : solver_(qp), part_(part), laws_(part.regions.size()) {}
    Eigen::VectorXd at(std::size_t region, const Eigen::VectorXd& th) const {
        std::shared_ptr<const AffineLaw> law;
        {
            std::lock_guard<std::mutex> lk(mu_);
            law = laws_[region];
        }
        if (!law) {
            law = std::make_shared<const AffineLaw>(solver_(part_.regions[region].active));
            std::lock_guard<std::mutex> lk(mu_);
            laws_[region] = law;
        }
        return law->K * th + law->k;
    }

  private:
    const LawSolver solver_;
    const Partition& part_;
    mutable std::mutex mu_;
    mutable std::vector<std::shared_ptr<const AffineLaw>> laws_;
};

// What one sample showed: the verdict, and for a feasible sample its region (-1: none) and
// the law's error there; exact: the exact reference QP decided.
struct SampleOutcome {
    QpStatus status = QpStatus::Optimal;
    bool scanned = false, exact = false;
    int region = -1;
    double error = 0;
};

// The fast path's acceptance: Tolerances::fast_agreement of tol. Where the fast QP's solution
// is less accurate (its KKT residual bounds no error in U for the crane's ill-conditioned H:
// 9e-5 seen at c = 5) the exact QP decides.

// First without an exact QP: the fast QP's solution at theta passes the KKT check the exact
// reference applies to its own rounded solutions (Tolerances::reference_kkt, multipliers >= 0),
// the region holding theta is one of its working set (so its law solves the same KKT system,
// in 50 digits), and that region's first move, the law the controller stores, agrees with the
// fast QP's to Tolerances::fast_agreement tol. Any other sample (infeasible for the fast QP, a larger
// residual, located in another active set's region, as under LICQ failure, or a difference)
// goes to the exact reference QP and the region's whole law, as all samples did; a region
// already located is not searched again.
SampleOutcome check_sample(const MpQP& qp, const QpOracle& oracle, const SampleLocator& where, const RegionLaws& laws,
                           const Partition& part, const Eigen::VectorXd& th, double tol) {
    SampleOutcome s;
    bool located = false;  // s.region and s.scanned hold where theta lies
    const DualQP::Result g = where.fast(th);
    if (g.feasible) {
        QPSolution d;
        d.U = g.U;
        d.lambda = Eigen::VectorXd::Zero(qp.A.rows());
        for (std::size_t k = 0; k < g.working.size(); ++k)
            d.lambda(g.working[k]) = g.lambda(static_cast<Eigen::Index>(k));
        set_kkt_residuals(qp, th, d);
        if (d.kkt_residual() <= Tolerances::reference_kkt && (d.lambda.array() >= 0).all()) {
            s.region = where.locate(th, g, s.scanned);
            located = true;
            if (s.region >= 0) {
                const CriticalRegion& r = part.regions[static_cast<std::size_t>(s.region)];
                const bool same_set = std::equal(r.active.begin(), r.active.end(), g.working.begin(), g.working.end());
                s.error = std::abs(r.K0.dot(th) + r.k0 - g.U(0));
                if (same_set && s.error <= Tolerances::fast_agreement * tol) return s;
            }
        }
    }
    s.exact = true;
    const QpOutcome o = oracle.solve(qp, th);
    s.status = o.status;
    if (!o.optimal()) return s;
    if (!located) s.region = where.locate(th, g, s.scanned);
    if (s.region < 0) return s;
    s.error = (laws.at(static_cast<std::size_t>(s.region), th) - o.solution.U).cwiseAbs().maxCoeff();
    return s;
}

// The sample's outcome counted in out; worst_theta is the first not-located sample, else
// the one of the largest error.
void count_sample(const SampleOutcome& s, const Eigen::VectorXd& th, double tol, SampleCheck& out) {
    out.exact += s.exact;
    if (s.status != QpStatus::Optimal) {
        ++(s.status == QpStatus::Infeasible ? out.infeasible : out.failed);
        return;
    }
    out.scanned += s.scanned;
    if (s.region < 0) {
        if (out.not_located++ == 0 && out.mismatched == 0) out.worst_theta = th;
        return;
    }
    if (s.error > tol) ++out.mismatched;
    if (s.error > out.max_error) {
        out.max_error = s.error;
        if (out.not_located == 0) out.worst_theta = th;
    }
}

}  // namespace

PartitionSummary summarize(const Partition& part) {
    PartitionSummary s;
    s.regions = part.regions.size();
    if (part.regions.empty()) return s;
    const double tol = first_move_grid(part);
    std::vector<std::vector<long long>> laws;
    std::vector<double> radii;
    std::size_t facets = 0;
    for (const auto& r : part.regions) {
        laws.push_back(first_move_cell(r, tol));
        radii.push_back(r.radius);
        facets += static_cast<std::size_t>(r.G.rows());
        s.max_facets = std::max(s.max_facets, static_cast<std::size_t>(r.G.rows()));
        if (r.K0.cwiseAbs().maxCoeff() <= tol) ++s.constant_first_move;
    }
    std::sort(laws.begin(), laws.end());
    s.first_move_laws = static_cast<std::size_t>(std::unique(laws.begin(), laws.end()) - laws.begin());
    std::sort(radii.begin(), radii.end());
    s.min_radius = radii.front();
    s.median_radius = radii[radii.size() / 2];
    s.mean_facets = static_cast<double>(facets) / static_cast<double>(s.regions);
    return s;
}

SampleCheck sample_check(const MpQP& qp, const QpOracle& oracle, const Partition& part, std::size_t samples, double tol,
                         std::uint64_t seed, int threads, double locate_tol) {
    const SampleLocator where(qp, part, locate_tol);
    const RegionLaws laws(qp, part);
    // The samples are drawn up front, so the result does not depend on the thread count.
    const std::vector<Eigen::VectorXd> thetas = random_points(qp.theta_box, samples, seed);
    SampleCheck out;
    out.samples = samples;
    std::mutex mu;
    const std::size_t stride = static_cast<std::size_t>(std::max(1, threads));
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < stride; ++t)
        pool.emplace_back([&, t] {
            for (std::size_t i = t; i < samples; i += stride) {
                const SampleOutcome s = check_sample(qp, oracle, where, laws, part, thetas[i], tol);
                std::lock_guard<std::mutex> lk(mu);
                count_sample(s, thetas[i], tol, out);
            }
        });
    for (auto& t : pool) t.join();
    return out;
}

namespace {

// The rows of the box as G theta <= w: row 2c + 1 is theta_c <= hi_c, row 2c is -theta_c <= -lo_c
// (FacetSource::Box's index).
void box_rows(const ParamBox& box, Eigen::MatrixXd& G, Eigen::VectorXd& w) {
    const Eigen::Index d = box.lo.size();
    G = Eigen::MatrixXd::Zero(2 * d, d);
    w.resize(2 * d);
    for (Eigen::Index c = 0; c < d; ++c) {
        G(2 * c, c) = -1;
        w(2 * c) = -box.lo(c);
        G(2 * c + 1, c) = 1;
        w(2 * c + 1) = box.hi(c);
    }
}

// Why region r (with law, its active set's) is not within its active set's critical region;
// "" when it is. The rows of that region, C theta <= e: each inactive row of A evaluated on the
// law, A_i (K theta + k) <= b_i + S_i theta, and -lambda_j(theta) <= 0 for each active row,
// each against its own tolerance; they are checked at the vertices of the region within the
// box, or by one LP each over it where those are not enumerated.
std::string region_fault(const MpQP& qp, const CriticalRegion& r, const AffineLaw& law, const Tolerances& tol) {
    const Eigen::Index d = qp.n_params(), m = qp.n_rows();
    Eigen::MatrixXd B;
    Eigen::VectorXd bw;
    box_rows(qp.theta_box, B, bw);
    for (Eigen::Index f = 0; f < r.G.rows(); ++f) {
        const FacetSource s = r.source[static_cast<std::size_t>(f)];
        const std::string facet = "facet " + std::to_string(f) + ": ";
        // Unit rows, as the engine writes them (to rounding): the certificate's matching and every
        // tolerance in theta units assume them.
        if (!(std::abs(r.G.row(f).norm() - 1) <= 1e-9)) return facet + "its normal is not of unit length";
        if (s.kind == FacetSource::Primal && s.index >= m)
            return facet + "source row " + std::to_string(s.index) + " out of range";
        if (s.kind == FacetSource::Dual && s.index >= r.active.size()) return facet + "source multiplier out of range";
        if (s.kind != FacetSource::Box) continue;
        // The certificate does not examine box facets: each must be the box row it names.
        if (s.index >= 2 * d || (r.G.row(f) - B.row(s.index)).cwiseAbs().maxCoeff() > tol.same_plane ||
            std::abs(r.w(f) - bw(s.index)) > tol.same_plane)
            return facet + "called a side of the box, which it is not";
    }
    const Eigen::Index na = static_cast<Eigen::Index>(r.active.size());
    // The largest |lambda| over the box: the multipliers' scale.
    const Eigen::VectorXd reach = qp.theta_box.lo.cwiseAbs().cwiseMax(qp.theta_box.hi.cwiseAbs());
    double lambda_scale = 1;
    for (Eigen::Index j = 0; j < na; ++j)
        lambda_scale = std::max(lambda_scale, std::abs(law.l(j)) + law.L.row(j).cwiseAbs().dot(reach));
    Eigen::MatrixXd C = qp.A * law.K - qp.S;
    Eigen::VectorXd e = qp.b - qp.A * law.k;
    Eigen::VectorXd limit = Eigen::VectorXd::Constant(m, law_match_tolerance(qp, tol));
    std::vector<std::string> what(static_cast<std::size_t>(m));
    for (Eigen::Index i = 0; i < m; ++i)
        what[static_cast<std::size_t>(i)] = "its law violates row " + std::to_string(i) + " of the constraints";
    for (Eigen::Index j = 0; j < na; ++j) {  // active row a has multiplier j of the law
        const Eigen::Index a = r.active[static_cast<std::size_t>(j)];
        C.row(a) = -law.L.row(j);
        e(a) = law.l(j);
        limit(a) = tol.law_match * lambda_scale;
        what[static_cast<std::size_t>(a)] = "the multiplier of its active row " + std::to_string(a) + " is negative";
    }
    const auto fault = [&](Eigen::Index i, double by, const Eigen::VectorXd& at) {
        return "it reaches beyond its active set's critical region: at theta = (" + join(at) + "), " +
               what[static_cast<std::size_t>(i)] + " by " + g3(by) + " (tolerance " + g3(limit(i)) + ")";
    };
    // A screen first, then an LP for each row it cannot clear. The screen: the region's
    // vertices where they are enumerated (within tol.vertex; on slivers thinner than that,
    // points near the region but far from it along its length count as vertices too, so a row
    // failing there is only a doubt) and the region lies in the box (its outer box does, so it
    // is bounded: the vertices span it); else an outer box of the region within the box. The
    // enumeration skips subsets of condition below 1e-10: a vertex it misses is one of rows
    // within 1e-10 of parallel, inside a sliver at the rows' resolution.
    const lp::Bounds box = poly::lp_bounds(qp.theta_box.lo, qp.theta_box.hi);
    const poly::BoundingBox outer = poly::outer_box(r.G, r.w, box);
    const Eigen::VectorXd margin = 1e-6 * (qp.theta_box.hi - qp.theta_box.lo);  // far above outer_box's widening
    const bool in_box = outer.valid && (outer.lo - qp.theta_box.lo + margin).minCoeff() >= 0 &&
                        (qp.theta_box.hi + margin - outer.hi).minCoeff() >= 0;
    Eigen::MatrixXd P(r.G.rows() + B.rows(), d);
    Eigen::VectorXd pw(P.rows());
    P << r.G, B;
    pw << r.w, bw;
    std::vector<Eigen::Index> doubt;
    Eigen::MatrixXd V;
    if (in_box && poly::vertices(r.G, r.w, tol.vertex, tol.max_vertex_subsets, V) && V.cols() > d) {
        const Eigen::VectorXd over = ((C * V).colwise() - e).rowwise().maxCoeff();
        for (Eigen::Index i = 0; i < m; ++i)
            if (!(over(i) <= limit(i))) doubt.push_back(i);
    } else {
        const poly::BoundingBox bb = in_box ? outer : poly::outer_box(P, pw, box);
        for (Eigen::Index i = 0; i < m; ++i)
            if (!bb.valid || !(bb.max_of(C.row(i)) - e(i) <= limit(i))) doubt.push_back(i);
    }
    const std::vector<int> rows = poly::all_rows(P.rows());
    for (const Eigen::Index i : doubt) {
        const lp::Result o = lp::maximize(P, pw, rows, C.row(i).transpose(), box);
        if (o.status == lp::Status::Infeasible) return "it is empty within the box";
        if (o.status != lp::Status::Optimal) return "an LP over it failed";
        if (!(o.value - e(i) <= limit(i))) return fault(i, o.value - e(i), o.x);
    }
    return "";
}

// The certificate's verdict in words, for a partition that is not certified.
std::string certificate_fault(const CoverageCertificate& c) {
    if (c.overlapping_facets > 0)
        return std::to_string(c.overlapping_facets) +
               " facets overlap another region's of another law (first at theta = (" + join(c.first_overlap) + "))";
    if (c.multiplicity != 1)
        return std::to_string(c.multiplicity) + " regions contain the probe point theta = (" + join(c.probe) +
               "), not 1";
    std::string first;
    if (!c.holes.empty())
        first = " (first hole at theta = (" + join(c.holes[0].point) + "), on facet " +
                std::to_string(c.holes[0].facet) + " of region " + std::to_string(c.holes[0].region) + ")";
    return "it does not cover the feasible set: " + std::to_string(c.uncovered) + " facets uncovered, " +
           std::to_string(c.missing) + " with a region missing across, " + std::to_string(c.probe_failures) +
           " probes without a QP verdict, " + std::to_string(c.undecided) + " undecided" + first;
}

}  // namespace

void recheck_partition(const MpQP& qp, const QpOracle& oracle, const Partition& part, std::size_t samples, int threads,
                       const std::string& what) {
    const double tol = law_match_tolerance(qp, part.tolerances);
    const LawSolver laws(qp);
    // Every region examined (in parallel); the first failing one in the file's order is named.
    std::vector<std::string> faults(part.regions.size());
    parallel(threads, part.regions.size(), [&](std::size_t i) {
        const CriticalRegion& r = part.regions[i];
        AffineLaw law;
        try {
            law = laws(r.active);
        } catch (const NumericalError&) {
            faults[i] = "its active set has linearly dependent rows";
            return;
        }
        const double off = std::max((law.K.row(0) - r.K0).cwiseAbs().maxCoeff(), std::abs(law.k(0) - r.k0));
        if (!(off <= tol)) {
            faults[i] =
                "its first-move law differs from its active set's by " + g3(off) + " (tolerance " + g3(tol) + ")";
            return;
        }
        faults[i] = region_fault(qp, r, law, part.tolerances);
    });
    for (std::size_t i = 0; i < faults.size(); ++i)
        if (!faults[i].empty())
            throw InputError(what + ": region " + std::to_string(i) + ": " + faults[i] + "; solve it again");
    const CoverageCertificate cert = coverage_certificate(qp, oracle, part, part.tolerances, threads);
    if (!certified(part, cert))
        throw InputError(what + ": not certified: " + certificate_fault(cert) + "; solve it again");
    const SampleCheck c = sample_check(qp, oracle, part, samples, tol, seeds::recheck, threads);
    if (c.passed()) return;
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "of %zu random parameters, %zu lie in no region, %zu in a region whose law is off by more than %.3g, "
                  "%zu without a QP verdict",
                  c.samples, c.not_located, c.mismatched, tol, c.failed);
    throw InputError(what + ": does not solve its problem: " + buf + " (first at theta = (" + join(c.worst_theta) +
                     ")); solve it again");
}

}  // namespace empcc
