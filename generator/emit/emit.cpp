#include "emit/emit.hpp"

#include "emit/embedded_files.hpp"
#include "emit/render.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace empcc {

const char* const generator_version = EMPCC_VERSION;

namespace {

// A C literal that reads back as exactly the stored value: the float nearest v (%.9g, 'f')
// or v itself (%.17g). NaN, Inf and floats out of range are generation errors.
std::string real_literal(double v, bool dbl, const std::string& what) {
    if (!std::isfinite(v)) throw NumericalError("generate: " + what + " is " + std::to_string(v) + " (not finite)");
    char buf[40];
    if (dbl) {
        std::snprintf(buf, sizeof buf, "%.17g", v);
    } else {
        const float f = static_cast<float>(v);
        if (!std::isfinite(f)) throw NumericalError("generate: " + what + " = " + std::to_string(v) + " overflows float");
        std::snprintf(buf, sizeof buf, "%.9g", static_cast<double>(f));
    }
    std::string s = buf;
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return dbl ? s : s + "f";
}

// Rows of `per_line` entries, indented, comma-separated.
template <class Format>
std::string write_array(std::size_t n, std::size_t per_line, const Format& entry) {
    std::string out;
    for (std::size_t i = 0; i < n; ++i) {
        if (i % per_line == 0) out += i ? ",\n    " : "    ";
        else out += ", ";
        out += entry(i);
    }
    return out;
}

}  // namespace

void check_prefix(const std::string& p) {
    const bool ok = !p.empty() && (std::isalpha(static_cast<unsigned char>(p[0])) || p[0] == '_') &&
                    std::all_of(p.begin(), p.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; });
    if (!ok) throw InputError("--prefix = '" + p + "': must be a C identifier ([A-Za-z_][A-Za-z0-9_]*)");
    if (p.size() > 24) throw InputError("--prefix = '" + p + "': at most 24 characters");
}

namespace {

std::string upper(std::string s) {
    for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

std::string fmt(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

}  // namespace

// Rounding a and b to float costs up to u (|a| |theta| + |b|), the dot product and the
// subtraction (N + 1) u (|a| |theta| + |b|) (u = 2^-24); twice their sum covers the terms of
// second order and the bound's own rounding.
double float_test_tolerance(const std::vector<Hyperplane>& planes, const ParamBox& box) {
    const Eigen::ArrayXd theta_max = box.lo.cwiseAbs().cwiseMax(box.hi.cwiseAbs()).array();
    double m = 0;
    for (const Hyperplane& h : planes) m = std::max(m, (h.a.transpose().array().abs() * theta_max).sum() + std::abs(h.b));
    const double u = std::ldexp(1.0, -24), tol = 2 * (static_cast<double>(box.lo.size()) + 2) * u * m;
    return std::nextafter(static_cast<float>(tol), std::numeric_limits<float>::infinity());
}

std::vector<GeneratedFile> emit_controller(const PointLocationTree& tree, const FirstMovePartition& fm,
                                           const ControllerInfo& info, const EmitOptions& opt, TableBytes* bytes) {
    check_prefix(opt.prefix);
    const bool dbl = opt.real_double;
    const std::size_t d = static_cast<std::size_t>(info.box.lo.size());
    const std::size_t n_nodes = tree.nodes.size(), n_laws = fm.laws.size(), n_planes = tree.planes.size();
    const std::uint64_t max_code = n_nodes + n_laws;  // the "no region" leaf
    const bool wide = max_code > 0xFFFF || n_planes > 0xFFFF;
    if (max_code > 0xFFFFFFFFull) throw NumericalError("generate: tree too large for 32-bit indices");
    const std::string index_t = wide ? "uint32_t" : "uint16_t";
    const auto code = [&](int child) {
        return child >= 0 ? static_cast<std::uint64_t>(child) : n_nodes + static_cast<std::uint64_t>(PointLocationTree::leaf_of(child));
    };
    const auto real = [&](double v, const std::string& what) { return real_literal(v, dbl, what); };

    std::map<std::string, std::string> v;
    v["PREFIX"] = opt.prefix;
    v["PREFIX_UPPER"] = v["GUARD"] = upper(opt.prefix);
    v["VERSION"] = generator_version;
    v["INPUT_NAME"] = info.input_name;
    v["INPUT_HASH"] = info.input_hash;
    v["REAL"] = dbl ? "double" : "float";
    v["INDEX_T"] = index_t;
    v["N_THETA"] = std::to_string(d);
    v["TS"] = real(info.Ts, "Ts");
    v["U_MIN"] = real(info.u_min, "u_min");
    v["U_MAX"] = real(info.u_max, "u_max");
    v["U_SAFE"] = real(info.u_safe, "u_safe");
    v["ALPHA"] = real(info.alpha, "alpha");
    v["DEPTH"] = std::to_string(tree.depth);
    v["REGIONS"] = std::to_string(info.regions);
    v["MERGED"] = std::to_string(info.merged_regions);
    v["LAWS"] = std::to_string(n_laws);
    v["NODES"] = std::to_string(n_nodes);
    v["PLANES"] = std::to_string(n_planes);
    v["ROOT"] = std::to_string(code(tree.root));

    std::string params;
    for (std::size_t i = 0; i < d; ++i)
        params += (i ? "\n" : "") + std::string(" *   theta[") + std::to_string(i) + "] " + info.parameters.at(i) + ", in [" +
                  fmt(info.box.lo(static_cast<Eigen::Index>(i))) + ", " + fmt(info.box.hi(static_cast<Eigen::Index>(i))) + "]";
    v["PARAMETERS"] = params;
    std::string table;
    for (const auto& [dx, a] : info.alpha_table) table += (table.empty() ? "" : "\n") + std::string(" *   dx_max ") + fmt(dx) + " m -> alpha " + fmt(a);
    const std::string P = upper(opt.prefix);
    if (info.jog) {
        v["REFERENCE_DOC"] = " * Jog reference: w1 = " + P + "_MPC_ALPHA while the button is pressed, 0 when released\n"
                             " * (negated for the other direction). alpha = " + fmt(info.alpha) +
                             " m/s keeps the predicted stopping overshoot\n * at dx_max = " + fmt(info.dx_max) +
                             " m. For another dx_max, interpolate this map:\n" + table;
        v["EXAMPLE_REFERENCE"] = "        theta[" + std::to_string(d - 1) + "] = button ? " + P + "_MPC_ALPHA : 0;  /* w1 */";
    } else {
        v["REFERENCE_DOC"] = " * theta as in the problem file (a generic mpQP; " + P + "_MPC_ALPHA is 0).";
        v["EXAMPLE_REFERENCE"] = "        (void)button;";
    }

    v["BOX_LO"] = write_array(d, d, [&](std::size_t i) { return real(info.box.lo(static_cast<Eigen::Index>(i)), "box_lo[" + std::to_string(i) + "]"); });
    v["BOX_HI"] = write_array(d, d, [&](std::size_t i) { return real(info.box.hi(static_cast<Eigen::Index>(i)), "box_hi[" + std::to_string(i) + "]"); });
    // C has no empty arrays: a tree that is one leaf keeps one unused plane and node.
    const std::size_t planes_rows = std::max<std::size_t>(n_planes, 1), node_rows = std::max<std::size_t>(n_nodes, 1);
    v["PLANES_LEN"] = std::to_string(planes_rows * (d + 1));
    const auto plane_entry = [&](std::size_t k) {  // entry k of the planes table: a, b per plane
        if (n_planes == 0) return 0.0;
        const Hyperplane& h = tree.planes[k / (d + 1)];
        const std::size_t j = k % (d + 1);
        return j < d ? h.a(static_cast<Eigen::Index>(j)) : h.b;
    };
    v["PLANES_DATA"] = write_array(planes_rows * (d + 1), d + 1, [&](std::size_t k) {
        return real(plane_entry(k), "planes[" + std::to_string(k) + "]");
    });
    // Float tables carry the planes' rounding residues and the float test's error bound, for
    // the runtime to redo tests that are too close to call in double (empcc_below).
    v["PLANE_RESIDUES"] = "";
    v["PLANE_RESIDUES_NAME"] = "NULL";
    v["PLANE_TOL"] = real(0, "plane_tol");
    if (!dbl) {
        const auto residue = [&](std::size_t k) {
            const double x = plane_entry(k);
            return x - static_cast<double>(static_cast<float>(x));
        };
        v["PLANE_RESIDUES"] = "/* per plane a - (float)a, b - (float)b: planes + residues is the generator's plane */\n"
                              "static const float " + opt.prefix + "_plane_residues[" + v["PLANES_LEN"] + "] = {\n" +
                              write_array(planes_rows * (d + 1), d + 1, [&](std::size_t k) {
                                  return real(residue(k), "plane_residues[" + std::to_string(k) + "]");
                              }) + "\n};\n\n";
        v["PLANE_RESIDUES_NAME"] = opt.prefix + "_plane_residues";
        v["PLANE_TOL"] = real(float_test_tolerance(tree.planes, info.box), "plane_tol");
    }
    v["NODES_LEN"] = std::to_string(node_rows);
    v["NODE_PLANE_DATA"] = write_array(node_rows, 16, [&](std::size_t k) {
        return std::to_string(n_nodes == 0 ? 0 : tree.nodes[k].plane) + "u";
    });
    v["CHILD_LEN"] = std::to_string(2 * node_rows);
    v["NODE_CHILD_DATA"] = write_array(2 * node_rows, 16, [&](std::size_t k) {
        return std::to_string(n_nodes == 0 ? 0 : code(tree.nodes[k / 2].child[k % 2])) + "u";
    });
    const std::size_t law_rows = std::max<std::size_t>(n_laws, 1);
    const std::size_t law_len = 2 * d + 1;  // K0, u0(c), c
    v["LAWS_LEN"] = std::to_string(law_rows * law_len);
    v["LAWS_DATA"] = write_array(law_rows * law_len, law_len, [&](std::size_t k) {
        if (n_laws == 0) return real(0, "laws");
        const FirstMoveLaw& l = fm.laws[k / law_len];
        const std::size_t j = k % law_len;
        // u_c is the law at c as stored: c rounded to float moves by ~1e-7, which sliver laws
        // (|K0| ~ 7e6 at c = 5) turn into 0.7 N if u_c is taken at the unrounded c.
        const Eigen::VectorXd c = dbl ? l.center : Eigen::VectorXd(l.center.cast<float>().cast<double>());
        const double x = j < d ? l.K0(static_cast<Eigen::Index>(j)) : j == d ? l.at(c) : c(static_cast<Eigen::Index>(j - d - 1));
        return real(x, "laws[" + std::to_string(k) + "]");
    });

    if (bytes) {
        const std::size_t r = dbl ? 8 : 4, ix = wide ? 4 : 2;
        bytes->planes = planes_rows * (d + 1) * r * (dbl ? 1 : 2);
        bytes->nodes = node_rows * 3 * ix;
        bytes->laws = law_rows * law_len * r;
        bytes->other = 2 * d * r;
    }
    const std::string p = opt.prefix;
    return {{p + "_mpc_config.h", render_template("templates/mpc_config.h.in", v)},
            {p + "_mpc.h", render_template("templates/mpc.h.in", v)},
            {p + "_mpc.c", render_template("templates/mpc.c.in", v)},
            {"empcc_pwa.h", embedded_file("runtime_c/empcc_pwa.h")},
            {"example_main.c", render_template("templates/example_main.c.in", v)},
            {"CMakeLists.txt", render_template("templates/CMakeLists.txt.in", v)}};
}

void write_files(const std::string& dir, const std::vector<GeneratedFile>& files) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw InputError("-o " + dir + ": cannot create the directory (" + ec.message() + ")");
    std::vector<fs::path> temps;
    const auto cleanup = [&] {
        for (const fs::path& t : temps) fs::remove(t, ec);
    };
    for (const GeneratedFile& f : files) {
        const fs::path tmp = fs::path(dir) / (f.name + ".empcc-tmp");
        temps.push_back(tmp);
        std::ofstream out(tmp, std::ios::binary);
        out << f.text;
        out.close();
        if (!out) {
            cleanup();
            throw InputError("-o " + dir + ": cannot write " + f.name);
        }
    }
    for (std::size_t i = 0; i < files.size(); ++i) {
        fs::rename(temps[i], fs::path(dir) / files[i].name, ec);
        if (ec) {
            cleanup();
            throw InputError("-o " + dir + ": cannot rename " + files[i].name + " into place (" + ec.message() + ")");
        }
    }
}

std::string file_hash(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot read");
    Fnv1a f;
    for (char c; in.get(c);) f.add(static_cast<unsigned char>(c));
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(f.h));
    return buf;
}

}  // namespace empcc
