// The engine's LPs through GLPK's dual simplex; failures go to the exact solver.
#include "lp.hpp"

#include <glpk.h>

namespace empcc::lp {

Result maximize(const Eigen::MatrixXd& G, const Eigen::VectorXd& w, const std::vector<int>& rows,
                const Eigen::VectorXd& c) {
    const int d = static_cast<int>(G.cols()), m = static_cast<int>(rows.size());
    glp_term_out(GLP_OFF);
    glp_prob* p = glp_create_prob();
    glp_set_obj_dir(p, GLP_MAX);
    glp_add_cols(p, d);
    for (int j = 0; j < d; ++j) {
        glp_set_col_bnds(p, j + 1, GLP_FR, 0, 0);
        glp_set_obj_coef(p, j + 1, c(j));
    }
    if (m > 0) glp_add_rows(p, m);
    std::vector<int> ia(1), ja(1);
    std::vector<double> ar(1);
    for (int r = 0; r < m; ++r) {
        glp_set_row_bnds(p, r + 1, GLP_UP, 0, w(rows[r]));
        for (int j = 0; j < d; ++j)
            if (G(rows[r], j) != 0.0) {
                ia.push_back(r + 1);
                ja.push_back(j + 1);
                ar.push_back(G(rows[r], j));
            }
    }
    glp_load_matrix(p, static_cast<int>(ia.size()) - 1, ia.data(), ja.data(), ar.data());
    glp_smcp parm;
    glp_init_smcp(&parm);
    parm.msg_lev = GLP_MSG_OFF;
    parm.meth = GLP_DUALP;   // primal simplex stalled for minutes on thin slabs
    parm.presolve = GLP_OFF; // the presolver reported feasible LPs infeasible
    parm.it_lim = 1000;      // these LPs take tens of iterations; more means cycling
    parm.tm_lim = 1000;
    Result res;
    if (glp_simplex(p, &parm) == 0) {
        switch (glp_get_status(p)) {
            case GLP_OPT:
                res.status = Status::Optimal;
                res.value = glp_get_obj_val(p);
                res.x.resize(d);
                for (int j = 0; j < d; ++j) res.x(j) = glp_get_col_prim(p, j + 1);
                break;
            case GLP_NOFEAS: res.status = Status::Infeasible; break;
            case GLP_UNBND: res.status = Status::Unbounded; break;
            default: break;
        }
    }
    glp_delete_prob(p);
    return res.status == Status::Optimal ? res : maximize_exact(G, w, rows, c);
}

}  // namespace empcc::lp
