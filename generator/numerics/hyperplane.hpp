// One definition of "the same hyperplane": unit rows (g, w) of g x <= w in canonical
// orientation (the largest |entry| of g positive), compared within a tolerance, and an index
// that finds every row on a hyperplane through a hash on a grid, looking in the neighbouring
// grid cells as well where rounding may have put a twin across a cell boundary.
#pragma once
#include <Eigen/Dense>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace empcc::hyperplane {

// (g, w) as one vector in canonical orientation; side is +1 if that is (g, w), -1 if it is
// (-g, -w) (the half-space g x <= w lies on the far side of the canonical one).
Eigen::VectorXd canonical(const Eigen::RowVectorXd& g, double w, int& side);

// The hash of the grid cell (step `quantum`) of the canonical (g, w): the same for (g, w) and
// (-g, -w), side telling them apart. Rows on one hyperplane share it unless rounding splits
// them; Index looks across.
std::uint64_t key(const Eigen::RowVectorXd& g, double w, double quantum, int& side);

// (g1, w1) and (g2, w2) are one hyperplane with the same orientation: no entry differs by
// more than tol.
bool same(const Eigen::RowVectorXd& g1, double w1, const Eigen::RowVectorXd& g2, double w2, double tol);

// The keys of every grid cell a canonical vector within tol (max-norm) of gw rounds to.
std::vector<std::uint64_t> keys_near(const Eigen::VectorXd& gw, double quantum, double tol);

// Rows with a value each; on(g, w, f) calls f(value, same_side) for every row added that is
// within tol of the hyperplane of (g, w), in the order they were added per grid cell.
template <class T>
class Index {
  public:
    Index(double quantum, double tol) : quantum_(quantum), tol_(tol) {}

    void add(const Eigen::RowVectorXd& g, double w, T value) {
        Entry e{Eigen::VectorXd(), 0, std::move(value)};
        e.gw = canonical(g, w, e.side);
        map_[cell_key(e.gw)].push_back(std::move(e));
    }

    template <class F>
    void on(const Eigen::RowVectorXd& g, double w, F&& f) const {
        int side = 0;
        const Eigen::VectorXd gw = canonical(g, w, side);
        for (const std::uint64_t k : keys_near(gw, quantum_, tol_)) {
            const auto it = map_.find(k);
            if (it == map_.end()) continue;
            for (const Entry& e : it->second)
                if ((e.gw - gw).cwiseAbs().maxCoeff() <= tol_) f(e.value, e.side == side);
        }
    }

  private:
    struct Entry {
        Eigen::VectorXd gw;
        int side;
        T value;
    };
    std::uint64_t cell_key(const Eigen::VectorXd& gw) const { return keys_near(gw, quantum_, 0).front(); }

    double quantum_, tol_;
    std::unordered_map<std::uint64_t, std::vector<Entry>> map_;
};

}  // namespace empcc::hyperplane
