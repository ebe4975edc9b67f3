// Random sampling, the same on every standard library: splitmix64 (Steele, Lea and Flood
// 2014) and a [0, 1) double from its top 53 bits (std::uniform_real_distribution's algorithm
// is left to the library, so its points, and what they decide, differed between them).
#pragma once
#include "core/problem.hpp"

#include <Eigen/Dense>

#include <cstdint>
#include <vector>

namespace empcc {

// The fixed seeds, one per thing drawn (same input, same result; distinct so that one check
// does not see the points of another).
namespace seeds {
// engine: the random starting points of the exploration besides the box centre (MpqpOptions).
constexpr std::uint64_t start_points = 1;
// engine: solve's sampled check of a fresh partition (empcc solve --samples).
constexpr std::uint64_t solve_check = 2;
// engine: the sampled part of the re-check of a partition read from a file (others than
// solve's check).
constexpr std::uint64_t recheck = 3;
// lookup: the samples of a tree's mean depth over the box (a statistic only).
constexpr std::uint64_t tree_depth = 4;
// explore: the samples estimating a candidate's fidelity to the full MPC.
constexpr std::uint64_t explore_estimate = 5;
// tools: empcc verify's random parameters when no seed is given to the library call (the
// command line draws a fresh one and prints it).
constexpr std::uint64_t verify = 1;
// lookup: the random points where a lattice is checked against the partition's laws.
constexpr std::uint64_t lattice_check = 6;
}  // namespace seeds

// splitmix64: a 64-bit state advanced by a constant, each output a mix of it.
class SplitMix64 {
  public:
    explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next();
    // Uniform in [0, 1): the top 53 bits times 2^-53.
    double uniform();

  private:
    std::uint64_t state_;
};

// n points uniform in the box, from a fixed seed (drawn in order, coordinate by coordinate:
// the same n, box and seed give the same points on every platform).
std::vector<Eigen::VectorXd> random_points(const ParamBox& box, std::size_t n, std::uint64_t seed);

}  // namespace empcc
