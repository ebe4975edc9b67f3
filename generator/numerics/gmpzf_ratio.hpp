// Internal: a quotient of two CGAL::Gmpzf as a double. Numerator and denominator of CGAL's
// exact solutions can both exceed the double range (~1e400 at c = 50), so divide the
// mantissas and add the exponents instead of converting each.
#pragma once
#include <CGAL/Gmpzf.h>

#include <cmath>

namespace empcc {

inline double gmpzf_ratio(const CGAL::Gmpzf& num, const CGAL::Gmpzf& den) {
    const auto [mn, en] = num.to_double_exp();
    const auto [md, ed] = den.to_double_exp();
    return std::ldexp(mn / md, static_cast<int>(en - ed));
}

}  // namespace empcc
