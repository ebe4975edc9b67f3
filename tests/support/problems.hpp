// Shared test fixtures: the paper crane with a chosen horizon.
#pragma once
#include "core/problem.hpp"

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

}  // namespace empcc::test
