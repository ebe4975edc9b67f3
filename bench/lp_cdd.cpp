// cddlib backend: its LP solver (dual simplex) in C double (ddf_*) and in GMP rationals
// (dd_* of libcddgmp, compiled with GMPRATIONAL), plus cddlib's own redundancy removal.
// cddlib has no warm start: every LP is built from the rows that are on.
#include "lp.hpp"
#include "cdd_native.hpp"

#ifdef EMPCC_BENCH_HAVE_CDD
#define GMPRATIONAL
extern "C" {
#include <cddlib/setoper.h>
#include <cddlib/cdd.h>
}

namespace empcc::bench {
namespace {

void init_cdd() {
    static const bool once = [] {
        dd_set_global_constants();  // GMP build: also sets the ddf_ constants it uses
        ddf_set_global_constants();
        return true;
    }();
    (void)once;
}

// The two arithmetic flavours of cddlib behind one set of names.
struct Float {
    using Matrix = ddf_MatrixPtr;
    using Lp = ddf_LPPtr;
    using Error = ddf_ErrorType;
    static constexpr const char* name = "cdd-float";
    static Matrix create(int m, int d) { return ddf_CreateMatrix(m, d); }
    static void set(ddf_Amatrix A, int i, int j, double v) { ddf_set_d(A[i][j], v); }
    static void set_obj(Matrix M, int j, double v) { ddf_set_d(M->rowvec[j], v); }
    static void setup(Matrix M) {
        M->representation = ddf_Inequality;
        M->numbtype = ddf_Real;
        M->objective = ddf_LPmax;
    }
    static Lp to_lp(Matrix M, Error* e) { return ddf_Matrix2LP(M, e); }
    static bool solve(Lp lp, Error* e) { return ddf_LPSolve(lp, ddf_DualSimplex, e) && *e == ddf_NoError; }
    static int status(Lp lp) {
        if (lp->LPS == ddf_Optimal) return LpAnswer::Optimal;
        if (lp->LPS == ddf_Inconsistent) return LpAnswer::Infeasible;
        if (lp->LPS == ddf_DualInconsistent) return LpAnswer::Unbounded;
        return LpAnswer::Failed;
    }
    static double get(const ddf_Arow row, int j) { return ddf_get_d(row[j]); }
    static double value(Lp lp) { return ddf_get_d(lp->optvalue); }
    static void free(Lp lp, Matrix M) {
        if (lp) ddf_FreeLPData(lp);
        ddf_FreeMatrix(M);
    }
    static set_type redundant(Matrix M, bool shooting, Error* e) {
        return shooting ? ddf_RedundantRowsViaShooting(M, e) : ddf_RedundantRows(M, e);
    }
    static bool ok(Error e) { return e == ddf_NoError; }
    static void clear(Error* e) { *e = ddf_NoError; }
    using Poly = ddf_PolyhedraPtr;
    using Family = ddf_SetFamilyPtr;
    static Poly dd(Matrix M, Error* e) { return ddf_DDMatrix2Poly(M, e); }
    static Family incidence(Poly P) { return ddf_CopyInputIncidence(P); }
    static void free_dd(Poly P, Family F) {
        if (F) ddf_FreeSetFamily(F);
        if (P) ddf_FreePolyhedra(P);
    }
};

struct Gmp {
    using Matrix = dd_MatrixPtr;
    using Lp = dd_LPPtr;
    using Error = dd_ErrorType;
    static constexpr const char* name = "cdd-gmp";
    static Matrix create(int m, int d) { return dd_CreateMatrix(m, d); }
    static void set(dd_Amatrix A, int i, int j, double v) { dd_set_d(A[i][j], v); }  // exact
    static void set_obj(Matrix M, int j, double v) { dd_set_d(M->rowvec[j], v); }
    static void setup(Matrix M) {
        M->representation = dd_Inequality;
        M->numbtype = dd_Rational;
        M->objective = dd_LPmax;
    }
    static Lp to_lp(Matrix M, Error* e) { return dd_Matrix2LP(M, e); }
    static bool solve(Lp lp, Error* e) { return dd_LPSolve(lp, dd_DualSimplex, e) && *e == dd_NoError; }
    static int status(Lp lp) {
        if (lp->LPS == dd_Optimal) return LpAnswer::Optimal;
        if (lp->LPS == dd_Inconsistent) return LpAnswer::Infeasible;
        if (lp->LPS == dd_DualInconsistent) return LpAnswer::Unbounded;
        return LpAnswer::Failed;
    }
    static double get(const dd_Arow row, int j) { return mpq_get_d(row[j]); }
    static double value(Lp lp) { return mpq_get_d(lp->optvalue); }
    static void free(Lp lp, Matrix M) {
        if (lp) dd_FreeLPData(lp);
        dd_FreeMatrix(M);
    }
    static set_type redundant(Matrix M, bool shooting, Error* e) {
        return shooting ? dd_RedundantRowsViaShooting(M, e) : dd_RedundantRows(M, e);
    }
    static bool ok(Error e) { return e == dd_NoError; }
    static void clear(Error* e) { *e = dd_NoError; }
    using Poly = dd_PolyhedraPtr;
    using Family = dd_SetFamilyPtr;
    static Poly dd(Matrix M, Error* e) { return dd_DDMatrix2Poly(M, e); }
    static Family incidence(Poly P) { return dd_CopyInputIncidence(P); }
    static void free_dd(Poly P, Family F) {
        if (F) dd_FreeSetFamily(F);
        if (P) dd_FreePolyhedra(P);
    }
};

// cddlib's H-format: rows (b_i, -a_i) meaning b_i - a_i x >= 0.
template <class Tr>
typename Tr::Matrix make_matrix(const Eigen::MatrixXd& A, const Eigen::VectorXd& rhs, const std::vector<int>& rows) {
    const int m = static_cast<int>(rows.size()), d = static_cast<int>(A.cols());
    typename Tr::Matrix M = Tr::create(m, d + 1);
    Tr::setup(M);
    for (int r = 0; r < m; ++r) {
        Tr::set(M->matrix, r, 0, rhs(rows[r]));
        for (int j = 0; j < d; ++j) Tr::set(M->matrix, r, j + 1, -A(rows[r], j));
    }
    return M;
}

template <class Tr>
class CddLp final : public LpSolver {
  public:
    CddLp() { init_cdd(); }
    std::string name() const override { return Tr::name; }
    bool exact() const override { return std::is_same<Tr, Gmp>::value; }
    std::vector<mpq_class> last_point_exact() const override { return last_; }

  protected:
    LpAnswer solve(const Eigen::VectorXd& c, double threshold) override {
        const int d = static_cast<int>(c.size());
        typename Tr::Matrix M = make_matrix<Tr>(A_, rhs_, rows_on());
        for (int j = 0; j < d; ++j) Tr::set_obj(M, j + 1, c(j));
        typename Tr::Error err;
        typename Tr::Lp lp = Tr::to_lp(M, &err);
        LpAnswer a;
        if (lp && Tr::solve(lp, &err)) a.status = static_cast<LpAnswer::Status>(Tr::status(lp));
        if (a.status == LpAnswer::Failed)
            ++failures["cdd error " + std::to_string(static_cast<int>(err)) + " LPS " +
                       std::to_string(lp ? static_cast<int>(lp->LPS) : -1)];
        if (a.status == LpAnswer::Optimal) {
            a.value = Tr::value(lp);
            a.x.resize(d);
            for (int j = 0; j < d; ++j) a.x(j) = Tr::get(lp->sol, j + 1);
            if constexpr (std::is_same<Tr, Gmp>::value) {
                mpq_class t(threshold);
                a.above = mpq_cmp(lp->optvalue, t.get_mpq_t()) > 0;
                last_.resize(static_cast<size_t>(d));
                for (int j = 0; j < d; ++j) last_[j] = mpq_class(lp->sol[j + 1]);
            } else {
                a.above = a.value > threshold + tol;
            }
        }
        Tr::free(lp, M);
        return a;
    }

  private:
    std::vector<mpq_class> last_;
};

std::unique_ptr<LpSolver> make_float() { return std::make_unique<CddLp<Float>>(); }
std::unique_ptr<LpSolver> make_gmp() { return std::make_unique<CddLp<Gmp>>(); }

template <class Tr>
std::vector<int> native(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, CddMethod method, bool& ok) {
    init_cdd();
    const int m = static_cast<int>(A.rows());
    std::vector<int> all(static_cast<size_t>(m));
    for (int i = 0; i < m; ++i) all[i] = i;
    typename Tr::Matrix M = make_matrix<Tr>(A, b, all);
    typename Tr::Error err = typename Tr::Error();
    Tr::clear(&err);
    std::vector<int> facets;
    if (method != CddMethod::DoubleDescription) {
        set_type red = Tr::redundant(M, method == CddMethod::Shooting, &err);
        ok = Tr::ok(err);
        for (int i = 0; i < m; ++i)
            if (!set_member(i + 1, red)) facets.push_back(i);
        set_free(red);
    } else {
        // Vertices by double description; in a full-dimensional polytope row i is a facet
        // iff the set of vertices on it is maximal (not inside another row's set).
        typename Tr::Poly P = Tr::dd(M, &err);
        ok = P && Tr::ok(err);
        typename Tr::Family F = ok ? Tr::incidence(P) : nullptr;
        if (F) {
            for (int i = 0; i < m; ++i) {
                set_type Fi = F->set[i];
                bool maximal = set_card(Fi) > 0;
                for (int k = 0; k < m && maximal; ++k)
                    if (k != i && set_subset(Fi, F->set[k]) && !set_subset(F->set[k], Fi)) maximal = false;
                if (maximal) facets.push_back(i);
            }
        }
        Tr::free_dd(P, F);
    }
    Tr::free(nullptr, M);
    return facets;
}

}  // namespace

void register_cdd(std::vector<SolverFactory>& all) {
    all.push_back({Float::name, false, &make_float});
    all.push_back({Gmp::name, true, &make_gmp});
}

bool cdd_available() { return true; }

std::vector<int> cdd_native_facets(const Eigen::MatrixXd& A, const Eigen::VectorXd& b, bool gmp, CddMethod method,
                                   bool& ok) {
    return gmp ? native<Gmp>(A, b, method, ok) : native<Float>(A, b, method, ok);
}

}  // namespace empcc::bench

#else
namespace empcc::bench {
void register_cdd(std::vector<SolverFactory>&) {}
bool cdd_available() { return false; }
std::vector<int> cdd_native_facets(const Eigen::MatrixXd&, const Eigen::VectorXd&, bool, CddMethod, bool& ok) {
    ok = false;
    return {};
}
}  // namespace empcc::bench
#endif
