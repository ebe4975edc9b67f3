#include "core/tolerances.hpp"

#include "core/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace empcc {

namespace {

// The choices, by name; engine entries are those a partition depends on.
struct Choice {
    const char* name;
    double Tolerances::*value;
    bool engine;
};
constexpr Choice choices[] = {
    {"min_radius", &Tolerances::min_radius, true},
    {"same_plane", &Tolerances::same_plane, true},
    {"vertex", &Tolerances::vertex, true},
    {"plane_key", &Tolerances::plane_key, true},
    {"parallel", &Tolerances::parallel, true},
    {"cover", &Tolerances::cover, true},
    {"thin_overlap", &Tolerances::thin_overlap, true},
    {"same_optimiser", &Tolerances::same_optimiser, true},
    {"law_match", &Tolerances::law_match, true},
    {"law_key", &Tolerances::law_key, true},
    {"probe_inside", &Tolerances::probe_inside, true},
    {"law_identity", &Tolerances::law_identity, false},
    {"merge", &Tolerances::merge, false},
    {"merge_refusal", &Tolerances::merge_refusal, false},
    {"keep_radius", &Tolerances::keep_radius, false},
    {"cap_min_radius", &Tolerances::cap_min_radius, false},
    {"plane_share", &Tolerances::plane_share, false},
    {"agree", &Tolerances::agree, false},
    {"thin_float", &Tolerances::thin_float, false},
    {"thin_double", &Tolerances::thin_double, false},
    {"verify_float", &Tolerances::verify_float, false},
    {"verify_double", &Tolerances::verify_double, false},
};

}  // namespace

std::vector<std::pair<std::string, double>> tolerance_entries(const Tolerances& tol) {
    std::vector<std::pair<std::string, double>> out;
    for (const Choice& c : choices) out.emplace_back(c.name, tol.*c.value);
    out.emplace_back("max_vertex_subsets", static_cast<double>(tol.max_vertex_subsets));
    out.emplace_back("lp_accuracy", Tolerances::lp_accuracy);
    out.emplace_back("lp_close_call", Tolerances::lp_close_call);
    out.emplace_back("redundant_row", Tolerances::redundant_row);
    out.emplace_back("zero_normal", Tolerances::zero_normal);
    out.emplace_back("precise_rounding", Tolerances::precise_rounding);
    out.emplace_back("dd_rounding", Tolerances::dd_rounding);
    out.emplace_back("dd_noise", Tolerances::dd_noise);
    out.emplace_back("resolved", Tolerances::resolved);
    out.emplace_back("kkt_min_pivot", Tolerances::kkt_min_pivot);
    out.emplace_back("reference_kkt", Tolerances::reference_kkt);
    out.emplace_back("symmetry", Tolerances::symmetry);
    return out;
}

bool set_tolerance(Tolerances& tol, const std::string& name, double value) {
    for (const Choice& c : choices)
        if (name == c.name) {
            tol.*c.value = value;
            return true;
        }
    if (name == "max_vertex_subsets" && value >= 0) {
        tol.max_vertex_subsets = static_cast<std::size_t>(value);
        return true;
    }
    return false;
}

bool same_engine_tolerances(const Tolerances& a, const Tolerances& b) {
    for (const Choice& c : choices)
        if (c.engine && a.*c.value != b.*c.value) return false;
    return a.max_vertex_subsets == b.max_vertex_subsets;
}

double u_scale(double u_min, double u_max) { return std::max(std::abs(u_min), std::abs(u_max)); }

std::string describe(const Tolerances& tol, const std::string& line_prefix) {
    std::string out;
    for (const auto& [name, value] : tolerance_entries(tol))
        out += (out.empty() ? "" : "\n") + line_prefix + name + " = " + exact_text(value);  // counts without exponent
    return out;
}

}  // namespace empcc
