// Odd symmetry u0(-theta) = -u0(theta): detected exactly in the mpQP, then only the half
// theta_j >= 0 of the first-move partition is stored and the runtime mirrors the other half
// (empcc_pwa.h). For the crane this holds whenever the force and velocity limits and the box are
// symmetric; it is never assumed.
#pragma once
#include "core/problem.hpp"
#include "lookup/merge.hpp"

namespace empcc {

// The map (U, theta) -> (-U, -theta) takes the mpQP into itself: f = 0 (the cost is then even),
// the box is symmetric (lo = -hi), and the constraint rows (A_i, b_i, S_i) are the rows
// (-A_k, b_k, -S_k) of a permutation of them, compared exactly as stored. H positive definite
// makes the optimiser unique, so U*(-theta) = -U*(theta) and the feasible set is symmetric.
bool is_odd(const MpQP& qp);

// The same for the controller's reference levels (mpc.reference = operator): the values are
// symmetric (v_i = -v_{n-1-i}); the tie rule of ReferenceLevels::snap is.
bool is_odd(const ReferenceLevels& levels);

// The axis j whose plane theta_j = 0 crosses the fewest regions of fm (each a cut the half
// partition adds), by the regions' bounding boxes; ties: the lowest j.
int mirror_axis(const FirstMovePartition& fm);

// fm restricted to theta_axis >= 0 (box.lo(axis) = 0): regions clipped to the half box (facets
// recomputed), those without interior there dropped, laws left without a region dropped (the
// rest keep their order), each law recentred in its largest remaining region.
FirstMovePartition half_partition(const FirstMovePartition& fm, int axis, const Tolerances& tol);

}  // namespace empcc
