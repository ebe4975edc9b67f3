// Reading partition files (the writer: partition_io.cpp). A file is untrusted input: every
// length and count is checked against the bytes that are left before anything is allocated,
// every number must be finite and every index in range, so a damaged or hostile file ends in an
// InputError naming it, never in an allocation of its claimed size or an assertion deeper down.
#include "engine/partition_format.hpp"
#include "engine/partition_io.hpp"

#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/json_input.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

namespace empcc {

namespace {

using nlohmann::json;
using namespace partition_format;

// Fuzz builds (tests/fuzz) do not compare checksums, the OSS-Fuzz convention, so that mutated
// inputs reach the parser behind them.
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
constexpr bool compare_checksums = false;
#else
constexpr bool compare_checksums = true;
#endif

// The choices are read back; the fixed accuracies must be the ones this build has.
Tolerances tolerances_of(const json& j, const std::string& path) {
    Tolerances tol;
    const auto fixed = tolerance_entries(tol);
    if (!j.is_object()) throw InputError(path + ": tolerances = " + j.dump() + ": object expected");
    for (const auto& [name, value] : fixed)
        if (!j.contains(name)) throw InputError(path + ": tolerances." + name + ": missing");
    for (const auto& item : j.items()) {
        if (!item.value().is_number())
            throw InputError(path + ": tolerances." + item.key() + " = " + item.value().dump() + ": number expected");
        const double v = item.value().get<double>();
        if (set_tolerance(tol, item.key(), v)) continue;
        const auto it = std::find_if(fixed.begin(), fixed.end(), [&](const auto& e) { return e.first == item.key(); });
        if (it == fixed.end()) throw InputError(path + ": tolerances." + item.key() + ": unknown");
        if (it->second != v)
            throw InputError(path + ": tolerances." + item.key() + " = " + std::to_string(v) + ": this empcc has " +
                             std::to_string(it->second));
    }
    return tol;
}

// The bytes of a binary partition file, read front to back with every count checked against
// what is left.
struct Bytes {
    const std::string& data;
    const std::string& path;
    std::size_t at = 0;

    [[noreturn]] void truncated(const char* what) const {
        throw InputError(path + ": truncated or damaged partition file (" + what + " at byte " + std::to_string(at) +
                         ")");
    }
    std::size_t left() const { return data.size() - at; }
    template <class T>
    T get(const char* what) {
        if (left() < sizeof(T)) truncated(what);
        T v;
        std::copy_n(data.data() + at, sizeof v, reinterpret_cast<char*>(&v));
        at += sizeof v;
        return v;
    }
    // A count of items of item_bytes each, refused if they cannot all be in the rest of the file.
    std::size_t count(std::uint64_t n, std::size_t item_bytes, const char* what) {
        if (n > left() / std::max<std::size_t>(item_bytes, 1)) truncated(what);
        return static_cast<std::size_t>(n);
    }
    double finite(const char* what) {
        const double v = get<double>(what);
        if (!std::isfinite(v))
            throw InputError(path + ": partition file: non-finite " + what + " at byte " + std::to_string(at - 8));
        return v;
    }
    void finite(double* p, Eigen::Index n, const char* what) {
        count(static_cast<std::uint64_t>(n), sizeof(double), what);
        for (Eigen::Index i = 0; i < n; ++i) p[i] = finite(what);
    }
    std::string text(const char* what) {
        const std::size_t n = count(get<std::uint64_t>(what), 1, what);
        std::string s = data.substr(at, n);
        at += n;
        return s;
    }
};

void read_region_bin(Bytes& in, const MpQP& qp, CriticalRegion& r) {
    const Eigen::Index d = qp.n_params();
    r.active.resize(in.count(in.get<std::uint32_t>("active-set size"), sizeof(std::uint16_t), "active set"));
    for (auto& a : r.active) {
        a = in.get<std::uint16_t>("active row");
        if (a >= qp.n_rows())
            throw InputError(in.path + ": partition file: active row " + std::to_string(a) + " of a problem with " +
                             std::to_string(qp.n_rows()) + " rows");
    }
    const std::size_t row_bytes = static_cast<std::size_t>(d + 1) * sizeof(double) + 3;  // G row, w, source
    const std::size_t nf = in.count(in.get<std::uint32_t>("facet count"), row_bytes, "facets");
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> G(nf, d);
    in.finite(G.data(), G.size(), "facet normal");
    r.G = G;
    r.w.resize(static_cast<Eigen::Index>(nf));
    in.finite(r.w.data(), r.w.size(), "facet offset");
    r.center.resize(d);
    in.finite(r.center.data(), d, "centre");
    r.radius = in.finite("radius");
    r.K0.resize(d);
    in.finite(r.K0.data(), d, "law");
    r.k0 = in.finite("law");
    for (std::size_t i = 0; i < nf; ++i) {
        const auto kind = in.get<std::uint8_t>("facet source");
        if (kind > FacetSource::Box)
            throw InputError(in.path + ": partition file: facet source kind " + std::to_string(kind));
        r.source.push_back({static_cast<FacetSource::Kind>(kind), in.get<std::uint16_t>("facet source")});
    }
}

// The content without its trailing checksum, once the checksum matches.
std::string checked_bin(const std::string& file, const std::string& path) {
    constexpr std::size_t m = sizeof bin_magic;
    if (file.size() < m || !std::equal(bin_magic, bin_magic + m - 1, file.begin()))
        throw InputError(path + ": not an empcc partition file");
    if (file[m - 1] != bin_magic[m - 1])
        throw InputError(path + ": partition file of format " + std::string(1, file[m - 1]) +
                         ", this empcc reads format " + std::string(1, bin_magic[m - 1]) + " (solve it again)");
    std::uint64_t stored = 0;
    if (file.size() < m + sizeof stored) throw InputError(path + ": truncated partition file (no checksum)");
    const std::size_t n = file.size() - sizeof stored;
    std::copy_n(file.data() + n, sizeof stored, reinterpret_cast<char*>(&stored));
    if (compare_checksums && bytes_hash(file.data(), n) != stored)
        throw InputError(path + ": partition file damaged (its checksum does not match its content)");
    return file.substr(0, n);
}

PartitionFile read_bin(const std::string& file, const std::string& path) {
    const std::string data = checked_bin(file, path);
    Bytes in{data, path};
    in.at = sizeof bin_magic;
    PartitionFile pf;
    pf.qp = parse_mpqp(in.text("problem"), path);
    pf.partition.tolerances = tolerances_of(parse_json(in.text("tolerances"), path), path);
    // A region takes at least its counts, centre, radius and law.
    const std::size_t min_region = 8 + static_cast<std::size_t>(2 * pf.qp.n_params() + 2) * sizeof(double);
    pf.partition.regions.resize(in.count(in.get<std::uint64_t>("region count"), min_region, "regions"));
    for (CriticalRegion& r : pf.partition.regions) read_region_bin(in, pf.qp, r);
    if (in.left() != 0)
        throw InputError(path + ": partition file: " + std::to_string(in.left()) + " bytes after the last region");
    return pf;
}

Eigen::MatrixXd matrix_of(const json& j, Eigen::Index cols) {
    Eigen::MatrixXd M(static_cast<Eigen::Index>(j.size()), cols);
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
        if (j.at(i).size() != static_cast<std::size_t>(cols))
            throw json::other_error::create(501, "a row of the wrong length", &j);
        for (Eigen::Index c = 0; c < cols; ++c) M(i, c) = j.at(i).at(c).get<double>();
    }
    return M;
}

Eigen::VectorXd vector_of(const json& j) {
    const auto v = j.get<std::vector<double>>();
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// v as a uint16 field: nlohmann's get<uint16_t> does not range-check, so -1, 65538 or 2.7
// would wrap or truncate into a valid index; field names it in the message.
std::uint16_t uint16_of(const json& v, const std::string& path, const std::string& field) {
    if (v.is_number_unsigned() && v.get<std::uint64_t>() <= 0xffff)
        return static_cast<std::uint16_t>(v.get<std::uint64_t>());
    if (v.is_number_integer() && v.get<std::int64_t>() >= 0 && v.get<std::int64_t>() <= 0xffff)
        return static_cast<std::uint16_t>(v.get<std::int64_t>());
    throw InputError(path + ": partition file: " + field + " = " + v.dump() + ": an integer in 0..65535 expected");
}

CriticalRegion region_of_json(const json& j, const MpQP& qp, const std::string& path, std::size_t index) {
    const Eigen::Index d = qp.n_params();
    const std::string at = "regions[" + std::to_string(index) + "].";
    CriticalRegion r;
    const json& active = j.at("active");
    if (!active.is_array())
        throw InputError(path + ": partition file: " + at + "active = " + active.dump() + ": array expected");
    for (std::size_t i = 0; i < active.size(); ++i)
        r.active.push_back(uint16_of(active[i], path, at + "active[" + std::to_string(i) + "]"));
    for (auto a : r.active)
        if (a >= qp.n_rows())
            throw InputError(path + ": partition file: active row " + std::to_string(a) + " out of range");
    r.G = matrix_of(j.at("G"), d);
    r.w = vector_of(j.at("w"));
    std::size_t f = 0;
    for (const json& s : j.at("facet_source")) {
        const std::string k = s.at("kind");
        if (k != "primal" && k != "dual" && k != "box")
            throw InputError(path + ": partition file: facet source kind \"" + k + "\"");
        r.source.push_back({k == "primal" ? FacetSource::Primal
                            : k == "dual" ? FacetSource::Dual
                                          : FacetSource::Box,
                            uint16_of(s.at("index"), path, at + "facet_source[" + std::to_string(f++) + "].index")});
    }
    r.center = vector_of(j.at("center"));
    r.radius = j.at("radius");
    r.K0 = vector_of(j.at("K0")).transpose();
    r.k0 = j.at("k0");
    if (r.w.size() != r.G.rows() || r.source.size() != static_cast<std::size_t>(r.G.rows()) || r.center.size() != d ||
        r.K0.size() != d)
        throw InputError(path + ": partition file: a region's sizes do not match (" + std::to_string(d) +
                         " parameters)");
    return r;
}

// Non-finite numbers cannot come from JSON (nlohmann refuses them) but can from the binary
// reader's callers' edits; one check for both. Finite ones are bounded as a problem's entries
// are (max_solvable_entry): a facet offset of 1e200 is no region the LPs can take.
void check_finite(const Partition& part, const std::string& path) {
    const auto bounded = [](const auto& m) { return m.allFinite() && m.cwiseAbs().maxCoeff() <= max_solvable_entry; };
    const auto bounded_1 = [](double v) { return std::isfinite(v) && std::abs(v) <= max_solvable_entry; };
    for (std::size_t i = 0; i < part.regions.size(); ++i) {
        const CriticalRegion& r = part.regions[i];
        if ((r.G.size() > 0 && !bounded(r.G)) || (r.w.size() > 0 && !bounded(r.w)) || !bounded(r.center) ||
            !bounded(r.K0) || !bounded_1(r.k0) || !bounded_1(r.radius)) {
            char what[96];
            std::snprintf(what, sizeof what, "a number that is not finite or beyond %g in magnitude",
                          max_solvable_entry);
            throw InputError(path + ": partition file: region " + std::to_string(i) + " has " + what);
        }
    }
}

}  // namespace

PartitionFile read_partition(const std::string& path) {
    const std::string data = read_file(path);
    PartitionFile pf;
    // nlohmann's own exceptions (a field of the wrong type) are an InputError naming the file,
    // from either format, never an internal error.
    try {
        if (ends_with(path, ".bin")) {
            pf = read_bin(data, path);
        } else {
            const json j = parse_json(data, path);
            if (!j.is_object() || j.value("format", "") != json_format)
                throw InputError(path + ": not an empcc partition file of format " + json_format + " (solve it again)");
            if (compare_checksums &&
                j.at("checksum").get<std::string>() !=
                    text_hash(j.at("problem").dump() + j.at("tolerances").dump() + j.at("regions").dump()))
                throw InputError(path + ": partition file damaged or edited (its checksum does not match its content)");
            pf.qp = parse_mpqp(j.at("problem").dump(), path);
            pf.partition.tolerances = tolerances_of(j.at("tolerances"), path);
            const json& regions = j.at("regions");
            for (std::size_t i = 0; i < regions.size(); ++i)
                pf.partition.regions.push_back(region_of_json(regions.at(i), pf.qp, path, i));
        }
    } catch (const json::exception& e) {
        throw InputError(path + ": bad partition file: " + e.what());
    }
    check_finite(pf.partition, path);
    if (pf.partition.regions.empty()) throw InputError(path + ": partition file holds no region");
    return pf;
}

}  // namespace empcc
