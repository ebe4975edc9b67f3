// Laws and critical regions of single active sets; the exploration is explorer.cpp.
#include "engine/mpqp.hpp"

#include "core/error.hpp"
#include "engine/critical_region.hpp"

namespace empcc {

bool region_of(const KktData& kd, const kkt::ActiveSet& W, double min_radius, CriticalRegion& reg, AffineLaw* law_out) {
    if (static_cast<int>(W.size()) > kd.qp.n_vars()) return false;
    AffineLaw local;
    AffineLaw& law = law_out ? *law_out : local;
    kkt::Candidate c;
    if (!kd.solve(W, law, &c) || c.empty) return false;
    reg.radius = poly::chebyshev(c.G, c.w, kd.box, reg.center);
    if (reg.radius <= min_radius) return false;
    const std::vector<int> facets = poly::facets(c.G, c.w, kd.box, reg.center);
    reg.active = W;
    reg.G.resize(static_cast<Eigen::Index>(facets.size()), c.G.cols());
    reg.w.resize(reg.G.rows());
    reg.source.clear();
    for (std::size_t i = 0; i < facets.size(); ++i) {
        reg.G.row(static_cast<Eigen::Index>(i)) = c.G.row(facets[i]);
        reg.w(static_cast<Eigen::Index>(i)) = c.w(facets[i]);
        reg.source.push_back(c.source[facets[i]]);
    }
    reg.K0 = law.K.row(0);
    reg.k0 = law.k(0);
    return true;
}

struct LawSolver::Data {
    KktData kd;
    explicit Data(const MpQP& q) : kd(q) {}
};

LawSolver::LawSolver(const MpQP& qp) : data_(std::make_unique<Data>(qp)) {}
LawSolver::~LawSolver() = default;

AffineLaw LawSolver::operator()(const std::vector<std::uint16_t>& active) const {
    AffineLaw law;
    if (!data_->kd.solve(active, law, nullptr))
        throw NumericalError("affine law: the active rows are linearly dependent");
    return law;
}

AffineLaw affine_law(const MpQP& qp, const std::vector<std::uint16_t>& active) { return LawSolver(qp)(active); }

std::optional<CriticalRegion> critical_region(const MpQP& qp, const std::vector<std::uint16_t>& active,
                                              double min_radius) {
    CriticalRegion reg;
    if (!region_of(KktData(qp), active, min_radius, reg)) return std::nullopt;
    return reg;
}

bool contains(const CriticalRegion& region, const Eigen::VectorXd& theta, double tol) {
    return ((region.G * theta - region.w).array() <= tol).all();
}

int locate(const Partition& partition, const Eigen::VectorXd& theta, double tol) {
    for (std::size_t i = 0; i < partition.regions.size(); ++i) {
        const CriticalRegion& r = partition.regions[i];
        if (contains(r, theta, tol)) return static_cast<int>(i);
    }
    return -1;
}

}  // namespace empcc
