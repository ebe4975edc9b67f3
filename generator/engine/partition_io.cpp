#include "engine/partition_io.hpp"
#include "engine/partition_format.hpp"

#include "core/error.hpp"
#include "core/files.hpp"
#include "core/hash.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace empcc {

namespace {

using nlohmann::json;
using namespace partition_format;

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
    return {{"H", matrix_json(qp.H)},
            {"f", vector_json(qp.f)},
            {"F", matrix_json(qp.F)},
            {"A", matrix_json(qp.A)},
            {"b", vector_json(qp.b)},
            {"S", matrix_json(qp.S)},
            {"theta_min", vector_json(qp.theta_box.lo)},
            {"theta_max", vector_json(qp.theta_box.hi)},
            {"theta_names", qp.theta_box.names},
            {"row_names", qp.row_names}};
}

json tolerances_json(const Tolerances& tol) {
    json j = json::object();
    for (const auto& [name, value] : tolerance_entries(tol)) j[name] = value;
    return j;
}

json region_json(const CriticalRegion& r, const AffineLaw& law) {
    json src = json::array();
    for (const FacetSource& s : r.source)
        src.push_back({{"kind", s.kind == FacetSource::Primal ? "primal"
                                : s.kind == FacetSource::Dual ? "dual"
                                                              : "box"},
                       {"index", s.index}});
    return {{"active", r.active},
            {"G", matrix_json(r.G)},
            {"w", vector_json(r.w)},
            {"facet_source", src},
            {"center", vector_json(r.center)},
            {"radius", r.radius},
            {"K0", vector_json(r.K0.transpose())},
            {"k0", r.k0},
            {"K", matrix_json(law.K)},
            {"k", vector_json(law.k)}};
}

template <class T>
void put(std::ostream& out, const T& v) {
    out.write(reinterpret_cast<const char*>(&v), sizeof v);
}

void put_doubles(std::ostream& out, const double* p, Eigen::Index n) {
    out.write(reinterpret_cast<const char*>(p), static_cast<std::streamsize>(n * sizeof(double)));
}

void put_string(std::ostream& out, const std::string& text) {
    put<std::uint64_t>(out, text.size());
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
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

// The layout: partition_format.hpp.
void write_bin(std::ostream& file, const MpQP& qp, const Partition& part) {
    std::ostringstream out;
    out.write(bin_magic, sizeof bin_magic);
    put_string(out, problem_json(qp).dump());
    put_string(out, tolerances_json(part.tolerances).dump());
    put<std::uint64_t>(out, part.regions.size());
    for (const CriticalRegion& r : part.regions) write_region_bin(out, r);
    const std::string bytes = out.str();
    file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    put<std::uint64_t>(file, bytes_hash(bytes.data(), bytes.size()));
}

void write_json(std::ostream& out, const MpQP& qp, const Partition& part) {
    const LawSolver laws(qp);
    json regions = json::array();
    for (const CriticalRegion& r : part.regions) regions.push_back(region_json(r, laws(r.active)));
    json problem = problem_json(qp);
    json tolerances = tolerances_json(part.tolerances);
    const std::string checksum = text_hash(problem.dump() + tolerances.dump() + regions.dump());
    out << json{{"format", json_format},
                {"problem", std::move(problem)},
                {"tolerances", std::move(tolerances)},
                {"regions", std::move(regions)},
                {"checksum", checksum}}
               .dump(1)
        << '\n';
}

}  // namespace

void check_partition_path(const std::string& path) {
    if (!ends_with(path, ".bin") && !ends_with(path, ".json"))
        throw OptionError("-o " + path + ": the partition file must end in .json or .bin");
}

void write_partition(const std::string& path, const MpQP& qp, const Partition& part) {
    check_partition_path(path);
    const bool bin = ends_with(path, ".bin");
    AtomicFile file(path);
    if (bin)
        write_bin(file.out(), qp, part);
    else
        write_json(file.out(), qp, part);
    file.commit();
}

}  // namespace empcc
