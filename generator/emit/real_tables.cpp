// The float and double tables: planes (float ones with their residues and test bound) and laws.
#include "emit/emit_internal.hpp"
#include "emit/render.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace empcc {

// Against the stored plane (float a, b plus their residues, each at most u |a_i|, u |b|), the
// float a theta - b is off by at most gamma_(N+1) (|a| |theta| + |b|) (N products and N sums,
// Higham's bound, u = 2^-24) plus u (|a| |theta| + |b|) of the residues: (N + 2) u to first
// order. The factor 1 + 2^-10 covers the second-order terms (~1e-6 relative) and the
// rounding of the bound's own float evaluation at run time ((N + 2) u relative).
float float_test_factor(std::size_t n_theta) {
    const double factor = (static_cast<double>(n_theta) + 2) * std::ldexp(1.0, -24) * (1 + std::ldexp(1.0, -10));
    return std::nextafter(static_cast<float>(factor), std::numeric_limits<float>::infinity());
}

double float_test_tolerance(const std::vector<Hyperplane>& planes, const ParamBox& box) {
    const Eigen::ArrayXd theta_max = box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs()).array();
    double m = 0;
    for (const Hyperplane& h : planes)
        m = std::max(m, (h.a.transpose().array().abs() * theta_max).sum() + std::abs(h.b));
    const double tol = float_test_factor(static_cast<std::size_t>(box.lo.size())) * m;
    return std::nextafter(static_cast<float>(tol), std::numeric_limits<float>::infinity());
}

PlaneResidues plane_residues(const std::vector<Hyperplane>& planes, const ParamBox& box) {
    PlaneResidues r;
    std::vector<double> x;
    double largest = 0;
    for (const Hyperplane& h : planes)
        for (Eigen::Index j = 0; j <= h.a.size(); ++j) {
            const double v = j < h.a.size() ? h.a(j) : h.b;
            x.push_back(v - static_cast<double>(static_cast<float>(v)));
            largest = std::max(largest, std::abs(x.back()));
        }
    // the largest power of two with largest / scale <= 32767, and at most 1 (no residues: 1)
    int e = 0;
    if (largest > 0) std::frexp(largest / 32767, &e);
    r.scale = std::ldexp(1.0, std::min(e, 0));
    for (const double v : x) r.q.push_back(static_cast<std::int16_t>(std::lround(v / r.scale)));
    // each stored residue is within scale / 2 of its own: |a theta - b| off by that times
    // (|theta|max summed + 1)
    if (largest > 0) r.error = r.scale / 2 * (box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs()).sum() + 1);
    return r;
}

}  // namespace empcc

namespace empcc::emit_detail {

// The planes a, b per row; for float tables also their rounding residues and the float test's
// error bound, for the runtime to redo tests that are too close to call in double (empcc_below).
void real_plane_tables(Values& v, const std::vector<Hyperplane>& planes, const ControllerInfo& info, const Layout& L) {
    const std::size_t len = L.plane_rows() * L.plane_len();
    const auto entry = [&](std::size_t k) {
        if (L.n_planes == 0) return 0.0;
        const Hyperplane& h = planes[k / L.plane_len()];
        const std::size_t j = k % L.plane_len();
        return j < L.d ? h.a(static_cast<Eigen::Index>(j)) : h.b;
    };
    v["PLANES_LEN"] = std::to_string(len);
    v["PLANES_DATA"] = write_array(len, L.plane_len(), [&](std::size_t k) {
        return real_literal(entry(k), L.dbl, "planes[" + std::to_string(k) + "]");
    });
    v["PLANES_DOC"] = "a (" + std::to_string(L.d) + " entries), b";
    v["PLANE_T"] = v.at("PREFIX") + "_real_t";
    v["PLANE_RESIDUES"] = "";
    const auto fields = [&](const std::string& residues, const std::string& tol, const std::string& err,
                            const std::string& scale) {
        v["PLANE_FIELDS"] = "    .plane_residues = " + residues + ",";
        v["FLOAT_FIELDS"] =
            ",\n    .plane_tol = " + tol + ",\n    .plane_err = " + err + ",\n    .residue_scale = " + scale;
    };
    if (L.dbl) {
        fields("NULL", real_literal(0, true, "plane_tol"), real_literal(0, true, "plane_err"),
               real_literal(1, true, "residue_scale"));
        return;
    }
    const PlaneResidues r = plane_residues(planes, info.box);
    if (!(r.error <= max_plane_error)) box_too_large(info, L.real, r.error);
    char scale_doc[64];
    std::snprintf(scale_doc, sizeof scale_doc, "%a, the plane within %.1e", r.scale, r.error);
    v["RESIDUE_SCALE_DOC"] = scale_doc;
    v["RESIDUES_DATA"] = write_array(
        len, L.plane_len(), [&](std::size_t k) { return L.n_planes == 0 ? std::string("0") : std::to_string(r.q[k]); });
    v["PLANE_RESIDUES"] = render_doc("float_residues", v) + "\n\n";
    fields(v.at("PREFIX") + "_plane_residues",
           real_literal(float_test_tolerance(planes, info.box), false, "plane_tol"),
           real_literal(float_test_factor(L.d), false, "plane_err"), real_literal(r.scale, false, "residue_scale"));
}

// Per law K0, u_c, c. u_c is the law at c as stored: c rounded to float moves by ~1e-7, which
// sliver laws (|K0| ~ 7e6 at c = 5) turn into 0.7 N if u_c is taken at the unrounded c.
void real_law_tables(Values& v, const std::vector<FirstMoveLaw>& laws, const Layout& L) {
    const std::size_t len = L.law_rows() * L.law_len();
    v["LAWS_DOC"] = "u0 = u_c + K0 (theta - c): K0 (" + std::to_string(L.d) + " entries), u_c, c (" +
                    std::to_string(L.d) + " entries)";
    v["LAWS_LEN"] = std::to_string(len);
    v["LAWS_DATA"] = write_array(len, L.law_len(), [&](std::size_t k) {
        if (L.n_laws == 0) return real_literal(0, L.dbl, "laws");
        const FirstMoveLaw& l = laws[k / L.law_len()];
        const std::size_t j = k % L.law_len();
        const Eigen::VectorXd c = L.dbl ? l.center : Eigen::VectorXd(l.center.cast<float>().cast<double>());
        const double x = j < L.d    ? l.K0(static_cast<Eigen::Index>(j))
                         : j == L.d ? l.at(c)
                                    : c(static_cast<Eigen::Index>(j - L.d - 1));
        return real_literal(x, L.dbl, "laws[" + std::to_string(k) + "]");
    });
}

}  // namespace empcc::emit_detail
