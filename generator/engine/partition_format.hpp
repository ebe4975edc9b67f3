// Internal: what the partition writer (partition_io.cpp) and reader (partition_read.cpp) share.
// Format 3 records the tolerance policy the partition was computed with and a checksum of the
// content (FNV-1a 64, text_hash in core/hash.hpp): damage is found before anything is parsed.
// The checksum guards against accidents, not against a deliberate edit; that is what the
// re-check where a partition is used is for (partition_of, pipeline/).
//
// Binary layout: magic, u64 length + problem JSON text, u64 length + tolerances JSON text,
// u64 region count, then per region u32 |active|, u16 active[], u32 facets, then doubles G
// (row-major), w, center, radius, K0, k0 and the facet sources as (u8 kind, u16 index); last
// the u64 FNV-1a of every byte before it. Laws K, k are recomputed on reading.
// JSON: {"format", "problem", "tolerances", "regions", "checksum"}, the checksum the text_hash of
// problem.dump() + tolerances.dump() + regions.dump() (compact dumps, which round-trip).
#pragma once
#include <string>

namespace empcc::partition_format {

constexpr char bin_magic[8] = {'E', 'M', 'P', 'C', 'C', 'P', 'T', '3'};
constexpr const char* json_format = "empcc-partition/3";

inline bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace empcc::partition_format
