// Internal: FNV-1a over a sequence of integers (active sets, rounded laws) or bytes.
#pragma once
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace empcc {

struct Fnv1a {
    std::uint64_t h = 1469598103934665603ull;
    void add(std::uint64_t v) { h = (h ^ v) * 1099511628211ull; }
};

// FNV-1a 64 of a byte string (partition file checksums), and as 16 hex digits (the controller
// manifest, the formulation's fingerprint, the JSON partition checksum).
inline std::uint64_t bytes_hash(const char* p, std::size_t n) {
    Fnv1a f;
    for (std::size_t i = 0; i < n; ++i) f.add(static_cast<unsigned char>(p[i]));
    return f.h;
}
inline std::string text_hash(const std::string& bytes) {
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(bytes_hash(bytes.data(), bytes.size())));
    return buf;
}

// s is a hash as text_hash writes it: 16 lowercase hex digits.
inline bool is_text_hash(const std::string& s) {
    return s.size() == 16 && s.find_first_not_of("0123456789abcdef") == std::string::npos;
}

// Hash of an active set (ascending row indices), for the visited-set maps.
struct ActiveSetHash {
    std::size_t operator()(const std::vector<std::uint16_t>& a) const {
        Fnv1a f;
        for (auto r : a) f.add(r);
        return static_cast<std::size_t>(f.h);
    }
};

}  // namespace empcc
