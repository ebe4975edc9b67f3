// 2-D slices of a partition, drawn with gnuplot: people would rather look than read.
#pragma once
#include "engine/mpqp.hpp"
#include "pipeline/pipeline.hpp"

#include <string>
#include <vector>

namespace empcc {

struct SliceOptions {
    int x = 0, y = 1;  // the two parameters on the axes
    Eigen::VectorXd at;  // values of the others (entries x and y are ignored)
    int pixels = 400;  // per axis
    double u_min = 0, u_max = 0;  // colour range of u0 (equal: the range found in the slice)
    std::string title;
};

struct SliceStats {
    std::size_t regions = 0;  // distinct regions in the slice
    std::size_t laws = 0;  // distinct first-move laws
    std::size_t infeasible = 0;  // pixels in no region
};

// The slice shown unless the options say otherwise: the box's centre, a crane's reference w1 at
// alpha (the jog as pressed) and its force limits as the colour range.
SliceOptions default_slice(const LoadedProblem& lp);

// Renders the slice to a PNG: each pixel coloured by u0 = K0 theta + k0 of its region
// (grey: no region), region boundaries black. Writes via a temporary file; InputError if
// gnuplot is missing or fails.
SliceStats plot_slice(const Partition& partition, const ParamBox& box, const SliceOptions& options,
                      const std::string& png_path);

}  // namespace empcc
