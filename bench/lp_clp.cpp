// Clp backend (COIN-OR): ClpSimplex with log level 0; warm variants keep one model of
// the whole pool (rows off = infinite upper bound) and its basis between solves.
#include "lp.hpp"

#ifdef EMPCC_BENCH_HAVE_CLP
#include <ClpSimplex.hpp>
#include <CoinPackedMatrix.hpp>

namespace empcc::bench {
namespace {

struct ClpOptions {
    const char* name;
    bool primal;  // primal simplex (else dual)
    bool warm;
};

class ClpLp final : public LpSolver {
  public:
    explicit ClpLp(ClpOptions o) : o_(o) {}
    std::string name() const override { return o_.name; }

  protected:
    void on_load() override {
        if (!o_.warm) return;
        std::vector<int> all(on_.size());
        for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
        model_ = std::make_unique<ClpSimplex>();
        build(*model_, all);
    }
    void on_row(int i) override {
        if (o_.warm) model_->setRowUpper(i, on_[i] ? rhs_(i) : COIN_DBL_MAX);
    }
    LpAnswer solve(const Eigen::VectorXd& c, double threshold) override {
        std::unique_ptr<ClpSimplex> fresh;
        ClpSimplex* m = model_.get();
        if (!o_.warm) {
            fresh = std::make_unique<ClpSimplex>();
            build(*fresh, rows_on());
            m = fresh.get();
        }
        for (int j = 0; j < c.size(); ++j) m->setObjectiveCoefficient(j, c(j));
        if (o_.primal)
            m->primal();
        else
            m->dual();
        LpAnswer a;
        if (m->isProvenOptimal())
            a.status = LpAnswer::Optimal;
        else if (m->isProvenPrimalInfeasible())
            a.status = LpAnswer::Infeasible;
        else if (m->isProvenDualInfeasible())
            a.status = LpAnswer::Unbounded;
        if (a.status != LpAnswer::Optimal)
            ++failures["Clp status " + std::to_string(m->status()) + "/" + std::to_string(m->secondaryStatus())];
        if (a.status == LpAnswer::Optimal) {
            a.value = m->objectiveValue();
            const double* x = m->primalColumnSolution();
            a.x = Eigen::Map<const Eigen::VectorXd>(x, c.size());
            a.above = a.value > threshold + tol;
        }
        return a;
    }

  private:
    void build(ClpSimplex& m, const std::vector<int>& rows) const {
        const int nr = static_cast<int>(rows.size()), d = static_cast<int>(A_.cols());
        std::vector<int> ri, ci;
        std::vector<double> v;
        for (int r = 0; r < nr; ++r)
            for (int j = 0; j < d; ++j)
                if (A_(rows[r], j) != 0.0) {
                    ri.push_back(r);
                    ci.push_back(j);
                    v.push_back(A_(rows[r], j));
                }
        const CoinPackedMatrix mat(true, ri.data(), ci.data(), v.data(), static_cast<CoinBigIndex>(v.size()));
        std::vector<double> collb(d, -COIN_DBL_MAX), colub(d, COIN_DBL_MAX), obj(d, 0.0);
        std::vector<double> rowlb(nr, -COIN_DBL_MAX), rowub(nr);
        for (int r = 0; r < nr; ++r) rowub[r] = on_[rows[r]] ? rhs_(rows[r]) : COIN_DBL_MAX;
        // CoinPackedMatrix sizes itself from the largest index seen: pad to the full shape.
        CoinPackedMatrix full(mat);
        full.setDimensions(nr, d);
        m.setLogLevel(0);
        m.loadProblem(full, collb.data(), colub.data(), obj.data(), rowlb.data(), rowub.data());
        m.setOptimizationDirection(-1);  // maximise
        m.setPrimalTolerance(1e-9);  // default 1e-7 is coarser than the thin regions here
        m.setDualTolerance(1e-9);
    }

    ClpOptions o_;
    std::unique_ptr<ClpSimplex> model_;
};

constexpr ClpOptions kClp[] = {
    {"clp-primal-warm", true, true},
    {"clp-dual-warm", false, true},
    {"clp-dual-cold", false, false},
};
template <int Index>
std::unique_ptr<LpSolver> make_clp() {
    return std::make_unique<ClpLp>(kClp[Index]);
}

}  // namespace

void register_clp(std::vector<SolverFactory>& all) {
    all.push_back({kClp[0].name, false, &make_clp<0>});
    all.push_back({kClp[1].name, false, &make_clp<1>});
    all.push_back({kClp[2].name, false, &make_clp<2>});
}

}  // namespace empcc::bench

#else
namespace empcc::bench {
void register_clp(std::vector<SolverFactory>&) {}
}  // namespace empcc::bench
#endif
