// Internal: what the partition writer (partition_io.cpp) and reader (partition_read.cpp) share.
// Format 2 records the tolerance policy the partition was computed with.
//
// Binary layout: magic, u64 length + problem JSON text, u64 length + tolerances JSON text,
// u64 region count, then per region u32 |active|, u16 active[], u32 facets, then doubles G
// (row-major), w, center, radius, K0, k0 and the facet sources as (u8 kind, u16 index). Laws
// K, k are recomputed on reading.
#pragma once
#include <string>

namespace empcc::partition_format {

constexpr char bin_magic[8] = {'E', 'M', 'P', 'C', 'C', 'P', 'T', '2'};
constexpr const char* json_format = "empcc-partition/2";

inline bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace empcc::partition_format
