#include "engine/partition_io.hpp"

#include "core/error.hpp"
#include "core/json_input.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace empcc {

namespace {

using nlohmann::json;
// Format 2 records the tolerance policy the partition was computed with.
constexpr char bin_magic[8] = {'E', 'M', 'P', 'C', 'C', 'P', 'T', '2'};
constexpr const char* json_format = "empcc-partition/2";

json matrix_json(const Eigen::MatrixXd& M) {
    json rows = json::array();
    for (Eigen::Index i = 0; i < M.rows(); ++i) {
        json row = json::array();
        for (Eigen::Index j = 0; j < M.cols(); ++j) row.push_back(M(i, j));
        rows.push_back(std::move(row));
    }
    return rows;
}

json vector_json(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

// The problem in the generic mpQP file format, so that parse_mpqp reads it back.
json problem_json(const MpQP& qp) {
    return {{"H", matrix_json(qp.H)},       {"f", vector_json(qp.f)},
            {"F", matrix_json(qp.F)},       {"A", matrix_json(qp.A)},
            {"b", vector_json(qp.b)},       {"S", matrix_json(qp.S)},
            {"theta_min", vector_json(qp.theta_box.lo)}, {"theta_max", vector_json(qp.theta_box.hi)},
            {"theta_names", qp.theta_box.names},         {"row_names", qp.row_names}};
}

json tolerances_json(const Tolerances& tol) {
    json j = json::object();
    for (const auto& [name, value] : tolerance_entries(tol)) j[name] = value;
    return j;
}

// The choices are read back; the fixed accuracies must be the ones this build has.
Tolerances tolerances_of(const json& j, const std::string& path) {
    Tolerances tol;
    const auto fixed = tolerance_entries(tol);
    for (const auto& [name, value] : fixed)
        if (!j.contains(name)) throw InputError(path + ": tolerances." + name + ": missing");
    for (const auto& item : j.items()) {
        const double v = item.value().get<double>();
        if (set_tolerance(tol, item.key(), v)) continue;
        const auto it = std::find_if(fixed.begin(), fixed.end(), [&](const auto& e) { return e.first == item.key(); });
        if (it == fixed.end()) throw InputError(path + ": tolerances." + item.key() + ": unknown");
        if (it->second != v)
            throw InputError(path + ": tolerances." + item.key() + " = " + std::to_string(v) +
                             ": this empcc has " + std::to_string(it->second));
    }
    return tol;
}

Eigen::MatrixXd matrix_of(const json& j, Eigen::Index cols) {
    Eigen::MatrixXd M(static_cast<Eigen::Index>(j.size()), cols);
    for (Eigen::Index i = 0; i < M.rows(); ++i)
        for (Eigen::Index c = 0; c < cols; ++c) M(i, c) = j.at(i).at(c).get<double>();
    return M;
}

Eigen::VectorXd vector_of(const json& j) {
    const auto v = j.get<std::vector<double>>();
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

json region_json(const CriticalRegion& r, const AffineLaw& law) {
    json src = json::array();
    for (const FacetSource& s : r.source)
        src.push_back({{"kind", s.kind == FacetSource::Primal ? "primal" : s.kind == FacetSource::Dual ? "dual" : "box"},
                       {"index", s.index}});
    return {{"active", r.active}, {"G", matrix_json(r.G)}, {"w", vector_json(r.w)}, {"facet_source", src},
            {"center", vector_json(r.center)}, {"radius", r.radius}, {"K0", vector_json(r.K0.transpose())},
            {"k0", r.k0}, {"K", matrix_json(law.K)}, {"k", vector_json(law.k)}};
}

CriticalRegion region_of_json(const json& j, Eigen::Index d) {
    CriticalRegion r;
    r.active = j.at("active").get<std::vector<std::uint16_t>>();
    r.G = matrix_of(j.at("G"), d);
    r.w = vector_of(j.at("w"));
    for (const json& s : j.at("facet_source")) {
        const std::string k = s.at("kind");
        r.source.push_back({k == "primal" ? FacetSource::Primal : k == "dual" ? FacetSource::Dual : FacetSource::Box,
                            s.at("index").get<std::uint16_t>()});
    }
    r.center = vector_of(j.at("center"));
    r.radius = j.at("radius");
    r.K0 = vector_of(j.at("K0")).transpose();
    r.k0 = j.at("k0");
    return r;
}

template <class T>
void put(std::ostream& out, const T& v) { out.write(reinterpret_cast<const char*>(&v), sizeof v); }
template <class T>
T get(std::istream& in) {
    T v{};
    if (!in.read(reinterpret_cast<char*>(&v), sizeof v)) throw InputError("partition file: truncated");
    return v;
}
void put_doubles(std::ostream& out, const double* p, Eigen::Index n) {
    out.write(reinterpret_cast<const char*>(p), static_cast<std::streamsize>(n * sizeof(double)));
}
void get_doubles(std::istream& in, double* p, Eigen::Index n) {
    if (!in.read(reinterpret_cast<char*>(p), static_cast<std::streamsize>(n * sizeof(double))))
        throw InputError("partition file: truncated");
}

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void put_string(std::ostream& out, const std::string& text) {
    put<std::uint64_t>(out, text.size());
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

std::string get_string(std::istream& in) {
    std::string text(get<std::uint64_t>(in), '\0');
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
    return text;
}

void write_region_bin(std::ostream& out, const CriticalRegion& r) {
    put<std::uint32_t>(out, static_cast<std::uint32_t>(r.active.size()));
    for (auto a : r.active) put(out, a);
    put<std::uint32_t>(out, static_cast<std::uint32_t>(r.G.rows()));
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> G = r.G;
    put_doubles(out, G.data(), G.size());
    put_doubles(out, r.w.data(), r.w.size());
    put_doubles(out, r.center.data(), r.center.size());
    put(out, r.radius);
    put_doubles(out, r.K0.data(), r.K0.size());
    put(out, r.k0);
    for (const FacetSource& s : r.source) {
        put<std::uint8_t>(out, s.kind);
        put(out, s.index);
    }
}

void read_region_bin(std::istream& in, Eigen::Index d, CriticalRegion& r) {
    r.active.resize(get<std::uint32_t>(in));
    for (auto& a : r.active) a = get<std::uint16_t>(in);
    const auto nf = get<std::uint32_t>(in);
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> G(nf, d);
    get_doubles(in, G.data(), G.size());
    r.G = G;
    r.w.resize(nf);
    get_doubles(in, r.w.data(), nf);
    r.center.resize(d);
    get_doubles(in, r.center.data(), d);
    r.radius = get<double>(in);
    r.K0.resize(d);
    get_doubles(in, r.K0.data(), d);
    r.k0 = get<double>(in);
    for (std::uint32_t i = 0; i < nf; ++i) {
        const auto kind = static_cast<FacetSource::Kind>(get<std::uint8_t>(in));
        r.source.push_back({kind, get<std::uint16_t>(in)});
    }
}

// Binary layout: magic, u64 length + problem JSON text, u64 length + tolerances JSON text,
// u64 region count, then per region
// u32 |active|, u16 active[], u32 facets, then doubles G (row-major), w, center, radius,
// K0, k0 and the facet sources as (u8 kind, u16 index). Laws K, k are recomputed on reading.
void write_bin(std::ostream& out, const MpQP& qp, const Partition& part) {
    out.write(bin_magic, sizeof bin_magic);
    put_string(out, problem_json(qp).dump());
    put_string(out, tolerances_json(part.tolerances).dump());
    put<std::uint64_t>(out, part.regions.size());
    for (const CriticalRegion& r : part.regions) write_region_bin(out, r);
}

PartitionFile read_bin(std::istream& in, const std::string& path) {
    char magic[sizeof bin_magic];
    if (!in.read(magic, sizeof magic) || !std::equal(magic, magic + sizeof magic, bin_magic))
        throw InputError(path + ": not an empcc partition file");
    PartitionFile pf;
    pf.qp = parse_mpqp(get_string(in), path);
    const std::string tolerances = get_string(in);
    try {
        pf.partition.tolerances = tolerances_of(json::parse(tolerances), path);
    } catch (const json::exception& e) {
        throw InputError(path + ": bad tolerances record: " + e.what());
    }
    pf.partition.regions.resize(get<std::uint64_t>(in));
    for (CriticalRegion& r : pf.partition.regions) read_region_bin(in, pf.qp.n_params(), r);
    return pf;
}

}  // namespace

void check_partition_path(const std::string& path) {
    if (!ends_with(path, ".bin") && !ends_with(path, ".json"))
        throw InputError("-o " + path + ": the partition file must end in .json or .bin");
}

void write_partition(const std::string& path, const MpQP& qp, const Partition& part) {
    check_partition_path(path);
    const bool bin = ends_with(path, ".bin");
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary);
        if (!out) throw InputError("-o " + path + ": cannot write " + tmp);
        if (bin) {
            write_bin(out, qp, part);
        } else {
            const LawSolver laws(qp);
            json regions = json::array();
            for (const CriticalRegion& r : part.regions) regions.push_back(region_json(r, laws(r.active)));
            out << json{{"format", json_format},
                        {"problem", problem_json(qp)},
                        {"tolerances", tolerances_json(part.tolerances)},
                        {"regions", regions}}
                       .dump(1)
                << '\n';
        }
        if (!out.flush()) {
            std::remove(tmp.c_str());
            throw InputError("-o " + path + ": write failed");
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw InputError("-o " + path + ": cannot rename " + tmp);
    }
}

PartitionFile read_partition(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open file");
    if (ends_with(path, ".bin")) return read_bin(in, path);
    PartitionFile pf;
    try {
        const json j = parse_json(read_file(path), path);
        if (j.value("format", "") != json_format)
            throw InputError(path + ": not an empcc partition file of format " + json_format + " (solve it again)");
        pf.qp = parse_mpqp(j.at("problem").dump(), path);
        pf.partition.tolerances = tolerances_of(j.at("tolerances"), path);
        for (const json& r : j.at("regions")) pf.partition.regions.push_back(region_of_json(r, pf.qp.n_params()));
    } catch (const json::exception& e) {
        throw InputError(path + ": bad partition file: " + e.what());
    }
    return pf;
}

}  // namespace empcc
