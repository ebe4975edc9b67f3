// Shared test fixtures: the paper crane with a chosen horizon.
#pragma once
#include "crane/crane_file.hpp"
#include "engine/mpqp.hpp"

#include <algorithm>
#include <cstdint>

#include <string>

namespace empcc::test {

inline std::string example(const std::string& name) { return std::string(EMPCC_SOURCE_DIR) + "/examples/" + name; }

// examples/paper_crane.json with the control horizon (and blocks/tail) replaced.
inline CraneProblem paper_crane(int c = 50, Tail tail = Tail::Zero, std::vector<int> blocks = {}) {
    CraneProblem pb = load_crane_problem(example("paper_crane.json"));
    pb.mpc.c = c;
    pb.mpc.tail = tail;
    pb.mpc.blocks = blocks.empty() ? std::vector<int>(static_cast<size_t>(c), 1) : blocks;
    return pb;
}

// min 1/2 |U|^2 - theta'U  s.t.  U0 <= 1 (twice), 2 U0 <= 2, U1 <= 1, U0 + U1 <= 2, theta in
// [-3, 3]^2: duplicated and parallel rows, LICQ failing on a set of positive measure (for
// theta > (1, 1) the optimum (1, 1) has five active rows with two variables).
inline MpQP degenerate_mpqp() {
    MpQP qp;
    qp.H = Eigen::Matrix2d::Identity();
    qp.f = Eigen::Vector2d::Zero();
    qp.F = -Eigen::Matrix2d::Identity();
    qp.A = Eigen::MatrixXd(5, 2);
    qp.A << 1, 0, 1, 0, 2, 0, 0, 1, 1, 1;
    qp.b = (Eigen::VectorXd(5) << 1, 1, 2, 1, 2).finished();
    qp.S = Eigen::MatrixXd::Zero(5, 2);
    qp.theta_box.lo = Eigen::Vector2d(-3, -3);
    qp.theta_box.hi = Eigen::Vector2d(3, 3);
    qp.theta_box.names = {"t0", "t1"};
    for (int r = 0; r < 5; ++r) qp.row_names.push_back("r" + std::to_string(r));
    return qp;
}

// A partition of degenerate_mpqp() with its corner region added again under the other
// independent subset of its active set (rows 0 and 1 are the same row): one law, twice.
inline Partition corner_described_twice(const Partition& p) {
    const auto corner =
        std::find_if(p.regions.begin(), p.regions.end(), [](const CriticalRegion& r) { return r.active.size() == 2; });
    Partition twice = p;
    if (corner == p.regions.end()) return twice;  // callers check the size
    CriticalRegion copy = *corner;
    for (std::uint16_t& row : copy.active)
        if (row <= 1) row = static_cast<std::uint16_t>(1 - row);
    twice.regions.push_back(copy);
    return twice;
}

}  // namespace empcc::test
