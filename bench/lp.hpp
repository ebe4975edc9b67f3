// A small LP interface for the benchmark: maximise c'x over a pool of rows
// {x : a_i x <= rhs_i} of which a subset is switched on, variables free. The pool stays
// loaded between solves so that solvers with warm starts (GLPK, Clp) can keep their basis;
// the others rebuild the LP from the rows that are on.
#pragma once
#include <Eigen/Dense>
#include <gmpxx.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

namespace empcc::bench {

struct LpAnswer {
    enum Status { Optimal, Infeasible, Unbounded, Failed } status = Failed;
    double value = 0;  // optimal value, rounded to double
    Eigen::VectorXd x;  // an optimal point, rounded to double
    bool above = false;  // value > threshold: decided exactly by exact solvers, else value > threshold + tol
};

class LpSolver {
  public:
    virtual ~LpSolver() = default;
    virtual std::string name() const = 0;
    virtual bool exact() const { return false; }

    // Loads the pool; every row starts switched on with rhs b_i.
    void load(const Eigen::MatrixXd& A, const Eigen::VectorXd& b);
    // Switches row i on with the given rhs, or off.
    void set_row(int i, bool on, double rhs);
    LpAnswer maximize(const Eigen::VectorXd& c, double threshold);
    // A feasible point of every LP until the next call (only the dense solver needs it).
    void set_start(const Eigen::VectorXd& x) { start_ = x; }
    // The last optimal point in exact rationals (exact solvers only).
    virtual std::vector<mpq_class> last_point_exact() const { return {}; }

    double tol = 1e-9;  // decision tolerance of floating-point solvers
    long lps = 0;  // LPs solved since construction
    std::map<std::string, long> failures;  // LPs that ended other than optimal, by reason (none should)

  protected:
    virtual void on_load() {}
    virtual void on_row(int /*i*/) {}
    virtual LpAnswer solve(const Eigen::VectorXd& c, double threshold) = 0;
    std::vector<int> rows_on() const;

    Eigen::MatrixXd A_;
    Eigen::VectorXd rhs_;
    std::vector<char> on_;
    Eigen::VectorXd start_;
};

// Backends compiled in (depending on the libraries found); each entry a fresh solver.
struct SolverFactory {
    std::string name;
    bool exact;
    std::unique_ptr<LpSolver> (*make)();
};
std::vector<SolverFactory> available_solvers();

// Registered by the backend files.
void register_glpk(std::vector<SolverFactory>&);
void register_clp(std::vector<SolverFactory>&);
void register_cdd(std::vector<SolverFactory>&);
void register_cgal(std::vector<SolverFactory>&);
void register_dense(std::vector<SolverFactory>&);

}  // namespace empcc::bench
