// The KKT solve of kkt.hpp in 50-digit binary floating point (Boost.Multiprecision), for
// every active set of the engine. Kept in its own translation unit: the templates are heavy.
#include "engine/kkt.hpp"

#include <boost/multiprecision/cpp_bin_float.hpp>
#include <boost/multiprecision/eigen.hpp>

#include <mutex>

namespace empcc::kkt {

using Precise = boost::multiprecision::cpp_bin_float_50;

// The double data are taken as exact (as by the reference QP): rows are dependent when S_W
// is singular up to the 50-digit rounding, whose Cholesky pivots then fall to ~1e-25 of the
// largest; Tolerances::kkt_min_pivot sits between that and the thinnest real slabs.

struct PreciseKkt::Impl {
    const MpQP& qp;
    std::once_flag once;
    std::unique_ptr<Products<Precise>> products;
};

PreciseKkt::PreciseKkt(const MpQP& qp) : impl_(new Impl{qp, {}, nullptr}) {}
PreciseKkt::~PreciseKkt() = default;

bool PreciseKkt::solve(const ActiveSet& W, AffineLaw& law, Candidate* rows) const {
    std::call_once(impl_->once, [this] { impl_->products = std::make_unique<Products<Precise>>(impl_->qp); });
    Law<Precise> precise;
    if (solve_law(*impl_->products, W, Tolerances::kkt_min_pivot, precise) != Conditioning::Good) return false;
    law = to_double(precise);
    if (rows) *rows = candidate_rows(*impl_->products, W, precise);
    return true;
}

}  // namespace empcc::kkt
