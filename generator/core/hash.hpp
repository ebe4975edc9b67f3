// Internal: FNV-1a over a sequence of integers (active sets, rounded laws).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace empcc {

struct Fnv1a {
    std::uint64_t h = 1469598103934665603ull;
    void add(std::uint64_t v) { h = (h ^ v) * 1099511628211ull; }
};

// Hash of an active set (ascending row indices), for the visited-set maps.
struct ActiveSetHash {
    std::size_t operator()(const std::vector<std::uint16_t>& a) const {
        Fnv1a f;
        for (auto r : a) f.add(r);
        return static_cast<std::size_t>(f.h);
    }
};

}  // namespace empcc
