#include "explore/candidates.hpp"

#include "core/json_input.hpp"

#include <cstdio>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <numeric>

namespace empcc {

namespace {

std::vector<int> uniform_blocks(int c, int n) {
    std::vector<int> b(static_cast<std::size_t>(n), c / n);
    for (int i = 0; i < c % n; ++i) ++b[static_cast<std::size_t>(i)];  // the longer blocks first
    return b;
}

// Lengths growing 1 : 2 : ... : n, rounded to sum c, each at least 1.
std::vector<int> front_loaded_blocks(int c, int n) {
    const double unit = 2.0 * c / (n * (n + 1.0));
    std::vector<int> b;
    int used = 0;
    for (int i = 1; i <= n; ++i) {
        const int target = static_cast<int>(std::lround(unit * i * (i + 1) / 2.0));
        b.push_back(std::max(1, std::min(target, c - (n - i)) - used));
        used += b.back();
    }
    b.back() += c - used;
    return b;
}

std::string blocks_name(const std::vector<int>& b, bool front) {
    return "b" + std::to_string(b.size()) + (front ? "f" : "");
}

}  // namespace

std::vector<Candidate> candidate_set(const CraneProblem& pb) {
    const int c = pb.mpc.c, p = pb.mpc.p;
    std::vector<std::pair<std::vector<int>, std::string>> blockings;
    for (int n : {1, 2, 3, 5, 10})
        if (n < c && n < static_cast<int>(pb.mpc.blocks.size()))
            blockings.push_back({uniform_blocks(c, n), blocks_name(uniform_blocks(c, n), false)});
    for (int n : {3, 5})
        if (2 * n <= c && n < static_cast<int>(pb.mpc.blocks.size()))
            blockings.push_back({front_loaded_blocks(c, n), blocks_name(front_loaded_blocks(c, n), true)});
    std::vector<int> firsts;
    for (int k : {5, 10, 15, 20, 30})
        if (k < static_cast<int>(pb.mpc.velocity_steps.size()) && k < p) firsts.push_back(k);
    const int every = std::max(1, p / 10);
    std::vector<Candidate> out{{"as-written", {}, 0, 0, false, false, false}};
    for (bool env : {false, true})
        for (int tail : {0, every})
            for (const auto& [blocks, bname] : blockings)
                for (int k : firsts)
                    if (tail == 0 || k + tail <= p)
                        out.push_back({bname + "-v" + std::to_string(k) + (tail ? "s" + std::to_string(tail) : "") +
                                           (env ? "-env" : ""),
                                       blocks, k, tail, env, false, false});
    // Cheapest first: blocks times velocity rows (the tail's rows count half: rarely active).
    const auto weight = [&pb](const Candidate& c) {
        return static_cast<double>(c.blocks.size()) *
               (c.velocity_first + 0.5 * (static_cast<double>(c.velocity_steps(pb).size()) - c.velocity_first));
    };
    std::stable_sort(out.begin() + 1, out.end(),
                     [&](const Candidate& a, const Candidate& b) { return weight(a) < weight(b); });
    return out;
}

Candidate other_tail(const Candidate& c, const CraneProblem& pb) {
    Candidate t = c;
    t.other_tail = !c.other_tail;
    if (c.other_tail)
        t.name = c.name.substr(0, c.name.rfind('-'));  // back to the file's tail
    else
        t.name += pb.mpc.tail == Tail::Zero ? "-hold" : "-zero";
    return t;
}

Candidate operator_reference(const Candidate& c) {
    Candidate t = c;
    t.operator_reference = true;
    t.name += "-w3";
    return t;
}

std::vector<int> Candidate::velocity_steps(const CraneProblem& pb) const {
    if (velocity_first == 0) return pb.mpc.velocity_steps;
    std::vector<int> steps(static_cast<std::size_t>(velocity_first));
    std::iota(steps.begin(), steps.end(), 1);
    if (velocity_every > 0)
        for (int k = velocity_first + velocity_every; k <= pb.mpc.p; k += velocity_every) steps.push_back(k);
    return steps;
}

CraneProblem apply_candidate(const CraneProblem& pb, const Candidate& cand, const ParamBox& envelope) {
    CraneProblem r = pb;
    if (!cand.blocks.empty()) r.mpc.blocks = cand.blocks;
    r.mpc.velocity_steps = cand.velocity_steps(pb);
    if (cand.envelope_box) r.domain = envelope;
    if (cand.other_tail) r.mpc.tail = pb.mpc.tail == Tail::Zero ? Tail::Hold : Tail::Zero;
    if (cand.operator_reference) r.mpc.reference = ReferenceHandling::Operator;
    return r;
}

std::string describe_candidate(const CraneProblem& pb, const Candidate& cand) {
    if (cand.as_written()) return "the formulation as written";
    std::string s;
    if (!cand.blocks.empty()) {
        s += "the " + std::to_string(pb.mpc.c) + " moves in " + std::to_string(cand.blocks.size()) + " blocks (";
        for (std::size_t i = 0; i < cand.blocks.size(); ++i) s += (i ? ", " : "") + std::to_string(cand.blocks[i]);
        s += ")";
    }
    if (cand.velocity_first > 0)
        s += std::string(s.empty() ? "" : "; ") + "cart-velocity limit on prediction steps 1-" +
             std::to_string(cand.velocity_first) +
             (cand.velocity_every ? " and every " + std::to_string(cand.velocity_every) + "th after them" : "") +
             " of " + std::to_string(pb.mpc.p);
    if (cand.other_tail)
        s += std::string(s.empty() ? "" : "; ") +
             (pb.mpc.tail == Tail::Zero ? "the last move held after the control horizon (the file: zero)"
                                        : "zero input after the control horizon (the file: the last move held)");
    if (cand.operator_reference)
        s += std::string(s.empty() ? "" : "; ") +
             "w1 only the operator's values 0 and +-alpha (one table per value, "
             "w1 answered at the nearest; dx_max is fixed)";
    if (cand.envelope_box)
        s += std::string(s.empty() ? "" : "; ") +
             "parameter box: the envelope the full MPC visits on the operator scripts, plus 20 % "
             "(w1 within +-1.05 alpha: dx_max is fixed)";
    return s;
}

bool dominates_in_size(const Candidate& b, const Candidate& a, const CraneProblem& pb) {
    if (a.as_written() || b.envelope_box != a.envelope_box || b.other_tail != a.other_tail ||
        b.operator_reference != a.operator_reference)
        return false;
    const std::size_t nb = b.blocks.empty() ? pb.mpc.blocks.size() : b.blocks.size();
    const std::size_t na = a.blocks.empty() ? pb.mpc.blocks.size() : a.blocks.size();
    const bool same_shape = b.blocks == a.blocks || b.blocks.empty();
    const std::vector<int> vb = b.velocity_steps(pb), va = a.velocity_steps(pb);
    const bool superset = std::includes(vb.begin(), vb.end(), va.begin(), va.end());
    return (same_shape && superset) || (vb == va && nb >= na && b.blocks.size() != a.blocks.size());
}

std::string crane_file_text(const CraneProblem& pb, const std::string& description) {
    using nlohmann::json;
    const auto interval = [&](int i) { return json::array({pb.domain.lo(i), pb.domain.hi(i)}); };
    json j = {
        {"description", description},
        {"crane",
         {{"mC", pb.crane.mC},
          {"mp", pb.crane.mp},
          {"l", pb.crane.l},
          {"Cc", pb.crane.Cc},
          {"Cp", pb.crane.Cp},
          {"g", pb.crane.g}}},
        {"limits",
         {{"u_min", pb.limits.u_min},
          {"u_max", pb.limits.u_max},
          {"xdot_min", pb.limits.xdot_min},
          {"xdot_max", pb.limits.xdot_max}}},
        {"mpc",
         {{"Ts", pb.mpc.Ts},
          {"p", pb.mpc.p},
          {"c", pb.mpc.c},
          {"lambda2", pb.mpc.lambda2},
          {"lambda_u", pb.mpc.lambda_u},
          {"blocks", pb.mpc.blocks},
          {"tail", pb.mpc.tail == Tail::Zero ? "zero" : "hold"},
          {"velocity_steps", pb.mpc.velocity_steps},
          {"reference", pb.mpc.reference == ReferenceHandling::Continuous ? "continuous" : "operator"}}},
        {"dx_max", pb.dx_max},
        {"domain",
         {{"cart_velocity", interval(0)},
          {"sway_angle", interval(1)},
          {"sway_rate", interval(2)},
          {"w1", interval(3)}}},
    };
    if (const auto& h = pb.hoist)
        j["hoist"] = {{"l_min", h->l_min}, {"l_max", h->l_max}, {"v_max", h->v_max}, {"a_max", h->a_max}};
    return dump_json(j, 2) + "\n";
}

}  // namespace empcc
