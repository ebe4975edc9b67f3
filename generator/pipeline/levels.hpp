// Controllers of a reference restricted to a few values (mpc.reference = "operator"): one
// partition per value of w1 in the other parameters, lifted to the full theta as the slab of
// the box that value answers (ReferenceLevels::slab). A lifted region is the level region
// times its slab; its law does not depend on w1 (the value's contribution is in k0), so the
// controller answers every w1 at the nearest value, as the formulation says. Merge, tree and
// emit then work on the lifted partition as on any other.
#pragma once
#include "engine/mpqp.hpp"
#include "lookup/merge.hpp"

#include <vector>

namespace empcc {

// parts[i]: the partition of the level problem of value i (level_problem). The slab rows are
// marked as box facets (they bound the problem, not a region of it).
Partition lift_levels(const std::vector<Partition>& parts, const ReferenceLevels& levels, const ParamBox& box);

// The same for first-move partitions; laws equal within the largest law_tol of the levels
// are one law (the saturated ones usually are), pieces without a law stay without.
FirstMovePartition lift_levels(const std::vector<FirstMovePartition>& parts, const ReferenceLevels& levels,
                               const ParamBox& box);

}  // namespace empcc
