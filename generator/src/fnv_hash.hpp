// Internal: FNV-1a over a sequence of integers (active sets, rounded laws).
#pragma once
#include <cstdint>

namespace empcc {

struct Fnv1a {
    std::uint64_t h = 1469598103934665603ull;
    void add(std::uint64_t v) { h = (h ^ v) * 1099511628211ull; }
};

}  // namespace empcc
