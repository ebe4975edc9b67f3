// GLPK backend: glp_simplex, messages off, presolver off unless asked (it discards the
// basis, so no warm start, and costs more than these tiny LPs).
#include "lp.hpp"

#ifdef EMPCC_BENCH_HAVE_GLPK
#include <glpk.h>

namespace empcc::bench {
namespace {

struct GlpkOptions {
    const char* name;
    int meth;  // GLP_PRIMAL or GLP_DUALP
    bool warm;  // keep one problem with the whole pool (rows off = free) and its basis
    bool presolve;  // cold only
    bool tight;  // tol_bnd = tol_dj = 1e-9 instead of GLPK's default 1e-7
};

class GlpkLp final : public LpSolver {
  public:
    explicit GlpkLp(GlpkOptions o) : o_(o) {
        glp_term_out(GLP_OFF);
        glp_init_smcp(&parm_);
        parm_.msg_lev = GLP_MSG_OFF;
        parm_.meth = o.meth;
        parm_.presolve = o.presolve ? GLP_ON : GLP_OFF;
        parm_.it_lim = 100000;  // guards: with the presolver on, one LP here ran for minutes
        parm_.tm_lim = 2000;  // ms
        if (o.tight) {  // the default 1e-7 is coarser than the thin regions here
            parm_.tol_bnd = 1e-9;
            parm_.tol_dj = 1e-9;
        }
    }
    ~GlpkLp() override {
        if (lp_) glp_delete_prob(lp_);
    }
    std::string name() const override { return o_.name; }

  protected:
    void on_load() override {
        if (!o_.warm) return;
        if (lp_) glp_delete_prob(lp_);
        lp_ = build(rows_all());
    }
    void on_row(int i) override {
        if (o_.warm) glp_set_row_bnds(lp_, i + 1, on_[i] ? GLP_UP : GLP_FR, 0.0, rhs_(i));
    }
    LpAnswer solve(const Eigen::VectorXd& c, double threshold) override {
        glp_prob* p = lp_;
        if (!o_.warm) p = build(rows_on());
        for (int j = 0; j < c.size(); ++j) glp_set_obj_coef(p, j + 1, c(j));
        LpAnswer a;
        int rc = glp_simplex(p, &parm_);
        if (rc != 0 && o_.warm) {  // e.g. a singular warm basis: restart from the standard one
            glp_std_basis(p);
            rc = glp_simplex(p, &parm_);
        }
        if (rc == 0) {
            const int st = glp_get_status(p);
            if (st == GLP_OPT)
                a.status = LpAnswer::Optimal;
            else if (st == GLP_NOFEAS)
                a.status = LpAnswer::Infeasible;
            else if (st == GLP_UNBND)
                a.status = LpAnswer::Unbounded;
            if (st != GLP_OPT) ++failures["glp_get_status " + std::to_string(st)];
        } else {
            ++failures["glp_simplex rc " + std::to_string(rc)];
        }
        if (a.status == LpAnswer::Optimal) {
            a.value = glp_get_obj_val(p);
            a.x.resize(c.size());
            for (int j = 0; j < c.size(); ++j) a.x(j) = glp_get_col_prim(p, j + 1);
            a.above = a.value > threshold + tol;
        }
        if (!o_.warm) glp_delete_prob(p);
        return a;
    }

  private:
    std::vector<int> rows_all() const {
        std::vector<int> r(on_.size());
        for (size_t i = 0; i < r.size(); ++i) r[i] = static_cast<int>(i);
        return r;
    }
    glp_prob* build(const std::vector<int>& rows) const {
        glp_prob* p = glp_create_prob();
        glp_set_obj_dir(p, GLP_MAX);
        const int m = static_cast<int>(rows.size()), d = static_cast<int>(A_.cols());
        glp_add_cols(p, d);
        for (int j = 1; j <= d; ++j) glp_set_col_bnds(p, j, GLP_FR, 0, 0);
        if (m > 0) {
            glp_add_rows(p, m);
            std::vector<int> ia(1), ja(1);
            std::vector<double> ar(1);
            for (int r = 0; r < m; ++r) {
                const int i = rows[r];
                glp_set_row_bnds(p, r + 1, on_[i] ? GLP_UP : GLP_FR, 0.0, rhs_(i));
                for (int j = 0; j < d; ++j)
                    if (A_(i, j) != 0.0) {
                        ia.push_back(r + 1);
                        ja.push_back(j + 1);
                        ar.push_back(A_(i, j));
                    }
            }
            glp_load_matrix(p, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
        }
        return p;
    }

    GlpkOptions o_;
    glp_smcp parm_{};
    glp_prob* lp_ = nullptr;
};

constexpr GlpkOptions kGlpk[] = {
    {"glpk-dual-warm", GLP_DUALP, true, false, true},      {"glpk-dual-warm-tol7", GLP_DUALP, true, false, false},
    {"glpk-primal-warm", GLP_PRIMAL, true, false, true},   {"glpk-primal-cold", GLP_PRIMAL, false, false, true},
    {"glpk-cold-presolve", GLP_PRIMAL, false, true, true},
};
template <int Index>
std::unique_ptr<LpSolver> make_glpk() {
    return std::make_unique<GlpkLp>(kGlpk[Index]);
}

}  // namespace

void register_glpk(std::vector<SolverFactory>& all) {
    all.push_back({kGlpk[0].name, false, &make_glpk<0>});
    all.push_back({kGlpk[1].name, false, &make_glpk<1>});
    all.push_back({kGlpk[2].name, false, &make_glpk<2>});
    all.push_back({kGlpk[3].name, false, &make_glpk<3>});
    all.push_back({kGlpk[4].name, false, &make_glpk<4>});
}

}  // namespace empcc::bench

#else
namespace empcc::bench {
void register_glpk(std::vector<SolverFactory>&) {}
}  // namespace empcc::bench
#endif
