// The KKT solve of kkt.hpp in 50-digit binary floating point (Boost.Multiprecision), for
// nearly dependent active rows. Kept in its own translation unit: the templates are heavy.
#include "kkt.hpp"

#include <boost/multiprecision/cpp_bin_float.hpp>
#include <boost/multiprecision/eigen.hpp>

#include <mutex>

namespace empcc::kkt {

using Precise = boost::multiprecision::cpp_bin_float_50;

// The double data fix S_W to ~1e-16 of its norm, so its Cholesky pivots to ~1e-8 of the
// largest: rows with a smaller pivot are dependent as far as the data can tell.
constexpr double precise_min_pivot = 1e-20;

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
    if (solve_law(*impl_->products, W, precise_min_pivot, precise) != Conditioning::Good) return false;
    law = to_double(precise);
    if (rows) *rows = candidate_rows(*impl_->products, W, precise);
    return true;
}

}  // namespace empcc::kkt
