// The reduced formulations the explorer tries for a crane: each is the crane file's MPC with
// some knobs changed (move blocking, the prediction steps that carry the cart-velocity limit,
// the parameter box). Each is an exact mpQP of its own; its controller is exact for it.
#pragma once
#include "crane/kept_fields.hpp"
#include "crane/crane_file.hpp"

#include <string>
#include <vector>

namespace empcc {

struct Candidate {
    std::string name;  // e.g. "b5-v10", "b3f-v15-env": file and cache name
    std::vector<int> blocks;  // empty: as in the file
    int velocity_first = 0;  // the limit on steps 1..k; 0: as in the file
    int velocity_every = 0;  // and on every such step after k up to p (a sparse tail); 0: none
    bool envelope_box = false;  // box: the envelope the scripts visit plus a margin
    bool other_tail = false;  // the tail the file does not use (zero <-> hold)
    bool operator_reference = false;  // w1 only 0 and +-alpha: one table per value (mpc.reference)
    bool as_written() const {
        return blocks.empty() && velocity_first == 0 && !envelope_box && !other_tail && !operator_reference;
    }
    // The prediction steps carrying the cart-velocity limit.
    std::vector<int> velocity_steps(const CraneProblem& pb) const;
};

// The file's own formulation first, then the reduced ones in order of increasing size
// (fewer blocks, fewer velocity steps first): uniform blocks (1, 2, 3, 5, 10 blocks, fewer
// than c) and front-loaded ones (lengths growing 1 : 2 : 3 ...), velocity limit on the first
// 5, 10, 15, 20, 30 steps (< p), alone or with a sparse tail (every p/10-th step after them:
// the later rows keep the reduced MPC from planning a cart speed the full one would not), each
// on the default box and on the envelope box.
std::vector<Candidate> candidate_set(const CraneProblem& pb);

// c with the other tail (name suffix "-hold" or "-zero"; applied twice: c again).
Candidate other_tail(const Candidate& c, const CraneProblem& pb);

// c with w1 restricted to the operator's values (name suffix "-w3"); the closed loop is c's:
// the operator scripts only send those values.
Candidate operator_reference(const Candidate& c);

// The crane problem of a candidate; envelope: the box to use when candidate.envelope_box.
CraneProblem apply_candidate(const CraneProblem& pb, const Candidate& candidate, const ParamBox& envelope);

// What differs from the file, in words ("50 moves in 5 blocks of 10; cart-velocity limit on
// steps 1-10").
std::string describe_candidate(const CraneProblem& pb, const Candidate& candidate);

// b is at least as large as a in every knob (more blocks, a superset of velocity steps, same
// box, tail and reference):
// its partition has at least as many regions, so a too-large a makes b too large.
bool dominates_in_size(const Candidate& b, const Candidate& a, const CraneProblem& pb);

// kept_fields_differing: crane/kept_fields.hpp.

// The crane file of pb (every field written out), with the given description.
std::string crane_file_text(const CraneProblem& pb, const std::string& description);

}  // namespace empcc
