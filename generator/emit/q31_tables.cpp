// The q31 (fixed-point) tables: formats, planes, laws and the box.
#include "emit/emit_internal.hpp"
#include "emit/render.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace empcc {

namespace {

// The power of two that scales m below 2^bits: m 2^f < 2^bits (bits for m = 0).
int frac_bits(double m, int bits) {
    if (!(m > 0)) return bits;
    int e = 0;
    std::frexp(m, &e);  // m < 2^e
    return bits - e;
}

// The bits X of theta's q31 values, |x_i| < 2^X: 29, less for many parameters, so that the plane
// test's 32-bit sum of the middle products, at most (2^29 + d 2^15) / 2 + d (2^X + 2^15) / 2
// (empcc_q31_below), stays below 2^31.
int theta_bits(std::size_t d) {
    int X = 29;
    const double n = static_cast<double>(d);
    while (X > 16 && (std::ldexp(1, 29) + n * 0x1p15) / 2 + n * (std::ldexp(1, X) + 0x1p15) / 2 >= 0x1p31) --X;
    return X;
}

// x rounded to an integer, half up (x + 0.5 would itself round for |x| >= 2^52, where x is one).
double round_half_up(double x) { return std::abs(x) >= 0x1p52 ? x : std::floor(x + 0.5); }

}  // namespace

namespace emit_detail {

long long scaled(double v, int frac, int mode, int bits, const std::string& what) {
    const double x = std::ldexp(v, frac);
    const double r = mode < 0 ? std::floor(x) : mode > 0 ? std::ceil(x) : round_half_up(x);
    if (!(std::abs(r) < std::ldexp(1.0, bits - 1)))
        throw NumericalError("generate --real q31: " + what + " = " + std::to_string(v) + " does not fit " +
                             std::to_string(bits) + "-bit fixed point");
    return static_cast<long long>(r);
}

}  // namespace emit_detail

using emit_detail::scaled;

FixedFormat fixed_format(const ParamBox& box, double u_scale) {
    FixedFormat f;
    const int X = theta_bits(static_cast<std::size_t>(box.lo.size()));
    for (Eigen::Index i = 0; i < box.lo.size(); ++i)
        f.theta_frac.push_back(frac_bits(std::max(std::abs(box.lo(i)), std::abs(box.hi(i))), X));
    f.u_frac = frac_bits(u_scale, 30);
    return f;
}

FixedPlanes fixed_planes(const std::vector<Hyperplane>& planes, const ParamBox& box, const FixedFormat& f) {
    const std::size_t d = f.theta_frac.size();
    double x_sum = 1;  // sum |x_i| over the box, + 1
    for (std::size_t i = 0; i < d; ++i) {
        const Eigen::Index j = static_cast<Eigen::Index>(i);
        x_sum += std::ldexp(std::max(std::abs(box.lo(j)), std::abs(box.hi(j))), f.theta_frac[i]);
    }
    const auto residue = [](double exact, double rounded) {  // exact - rounded is exact in double
        return static_cast<std::int16_t>(std::clamp(round_half_up((exact - rounded) * 65536), -32768.0, 32767.0));
    };
    FixedPlanes out;
    for (std::size_t k = 0; k < planes.size(); ++k) {
        const Hyperplane& h = planes[k];
        double sum = 0;
        for (std::size_t i = 0; i < d; ++i)
            sum += std::abs(std::ldexp(h.a(static_cast<Eigen::Index>(i)), -f.theta_frac[i]));
        if (!(sum > 0)) throw std::logic_error("emit: tree plane " + std::to_string(k) + " has no normal");
        int E = frac_bits(sum, 29);
        if (std::abs(h.b) > 0) E = std::min(E, frac_bits(std::abs(h.b), 60));
        for (std::size_t i = 0; i <= d; ++i) {
            const double exact =
                i < d ? std::ldexp(h.a(static_cast<Eigen::Index>(i)), E - f.theta_frac[i]) : std::ldexp(h.b, E);
            const double rounded = round_half_up(exact);
            out.residues.push_back(residue(exact, rounded));
            if (i == d) {
                out.b.push_back(static_cast<std::int64_t>(rounded));
                continue;
            }
            const long long a = static_cast<long long>(rounded);  // = hi 2^16 + lo, lo in [-2^15, 2^15)
            const long long lo = ((a % 65536) + 65536 + 32768) % 65536 - 32768;
            out.a.push_back(static_cast<std::int16_t>((a - lo) / 65536));
            out.a.push_back(static_cast<std::int16_t>(lo));
        }
        out.error = std::max(out.error, std::ldexp(x_sum, -16 - E));
    }
    return out;
}

namespace emit_detail {

// The box x_i = theta_i 2^f_i rounded inwards, so a clamped theta lies in the generator's box.
std::pair<std::vector<long long>, std::vector<long long>> fixed_box(const ParamBox& box, const FixedFormat& f) {
    std::vector<long long> lo, hi;
    for (Eigen::Index i = 0; i < box.lo.size(); ++i) {
        const int fi = f.theta_frac[static_cast<std::size_t>(i)];
        lo.push_back(scaled(box.lo(i), fi, +1, 32, "box_lo[" + std::to_string(i) + "]"));
        hi.push_back(scaled(box.hi(i), fi, -1, 32, "box_hi[" + std::to_string(i) + "]"));
    }
    return {lo, hi};
}

// The q31 plane tables (FixedPlanes), one unused plane if there is none (C has no
// empty arrays).
double fixed_plane_tables(Values& v, const std::vector<Hyperplane>& planes, const ControllerInfo& info, const Layout& L) {
    FixedPlanes f = fixed_planes(planes, info.box, L.fixed);
    if (L.n_planes == 0) {
        f.a.assign(2 * L.d, 0);
        f.b.assign(1, 0);
        f.residues.assign(L.d + 1, 0);
    }
    const std::vector<std::int16_t>& halves = f.a;
    const std::vector<std::int64_t>& B = f.b;
    const std::vector<std::int16_t>& R = f.residues;
    const std::string& p = v.at("PREFIX");
    v["PLANES_DOC"] = "A_i = a_i 2^-f_i 2^E rounded (" + std::to_string(L.d) +
                      " entries), E the plane's own scale, each as hi, lo: A_i = hi 2^16 + lo";
    v["PLANE_T"] = "int16_t";
    v["PLANES_LEN"] = std::to_string(halves.size());
    v["PLANES_DATA"] = write_array(halves.size(), 2 * L.d, [&](std::size_t k) { return std::to_string(halves[k]); });
    v["PLANE_B_LEN"] = std::to_string(B.size());
    v["PLANE_B_DATA"] =
        write_array(B.size(), 4, [&](std::size_t k) { return "INT64_C(" + std::to_string(B[k]) + ")"; });
    v["RESIDUES_LEN"] = std::to_string(R.size());
    v["RESIDUES_DATA"] = write_array(R.size(), L.d + 1, [&](std::size_t k) { return std::to_string(R[k]); });
    v["PLANE_RESIDUES"] = render_doc("q31_plane_arrays", v) + "\n\n";
    v["PLANE_FIELDS"] = "    .plane_b = " + p + "_plane_b,\n    .plane_residues = " + p + "_plane_residues,";
    v["FLOAT_FIELDS"] = "";
    return f.error;
}

// q31 laws: per law K_i = K0_i 2^(g - f_i) 2^s rounded, with the largest s <= 62 that keeps
// sum |K_i| within 2^30 + d/2, c_i = center_i 2^f_i rounded, y_c = the law at that c, 2^g,
// rounded, and s (empcc_q31_law). Returns the bound on |u0 - the double law clamped| over the
// box: 2^-g (1/2 for y_c, 1/2 for the final rounding, 1 for the inward-rounded force range,
// plus sum |K_i 2^-s - K0_i 2^(g - f_i)| max |x_i - c_i|).
double fixed_law_tables(Values& v, const std::vector<FirstMoveLaw>& laws, const ControllerInfo& info, const Layout& L) {
    const auto [lo, hi] = fixed_box(info.box, L.fixed);
    const int g = L.fixed.u_frac;
    std::vector<long long> rows;
    double error = 0;
    for (std::size_t l = 0; l < L.n_laws; ++l) {
        const FirstMoveLaw& law = laws[l];
        const std::string what = "law " + std::to_string(l);
        std::vector<long long> c(L.d);
        Eigen::VectorXd c_theta(static_cast<Eigen::Index>(L.d));
        double sum = 0;
        for (std::size_t i = 0; i < L.d; ++i) {
            const Eigen::Index j = static_cast<Eigen::Index>(i);
            c[i] = scaled(law.center(j), L.fixed.theta_frac[i], 0, 32, what + " centre[" + std::to_string(i) + "]");
            c_theta(j) = std::ldexp(static_cast<double>(c[i]), -L.fixed.theta_frac[i]);
            sum += std::abs(std::ldexp(law.K0(j), g - L.fixed.theta_frac[i]));
        }
        const int shift = sum > 0 ? std::min(62, frac_bits(sum, 30)) : 0;
        if (shift < 0)
            throw NumericalError("generate --real q31: " + what + "'s gain (sum |K0_i| max |theta_i| = " +
                                 std::to_string(sum) + " units of u0's resolution) is too large for 64-bit sums");
        double e = 2 + (shift > 0 ? 0 : -0.5);  // no final rounding without a shift
        for (std::size_t i = 0; i < L.d; ++i) {
            const double exact = std::ldexp(law.K0(static_cast<Eigen::Index>(i)), g - L.fixed.theta_frac[i] + shift);
            const double K = round_half_up(exact);
            rows.push_back(static_cast<long long>(K));
            const double d_max = static_cast<double>(std::max(std::llabs(hi[i] - c[i]), std::llabs(lo[i] - c[i])));
            e += std::ldexp(std::abs(exact - K), -shift) * d_max;
        }
        rows.insert(rows.end(), c.begin(), c.end());
        rows.push_back(scaled(law.at(c_theta), g, 0, 32, what + " at its centre"));
        rows.push_back(shift);
        error = std::max(error, std::ldexp(e, -g));
    }
    if (L.n_laws == 0) rows.assign(L.law_len(), 0);  // one unused law
    v["LAWS_DOC"] = "y = y_c + round(K (x - c) 2^-s): K (" + std::to_string(L.d) + " entries), c (" +
                    std::to_string(L.d) + " entries), y_c, s";
    v["LAWS_LEN"] = std::to_string(rows.size());
    v["LAWS_DATA"] = write_array(rows.size(), L.law_len(), [&](std::size_t k) { return std::to_string(rows[k]); });
    return error * (1 + 1e-12);  // the bound's own double rounding
}

}  // namespace emit_detail

}  // namespace empcc
