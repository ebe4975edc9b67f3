// Partition files written by `empcc solve -o FILE`: JSON (readable, for tools and plots)
// or a compact little-endian binary (".bin", for 10^5+ regions). Both hold, per region, the
// active set, the facets G theta <= w, the Chebyshev ball, the first-move law and the full
// law U = K theta + k. Files are written through AtomicFile (core/files.hpp), so a failed run
// leaves no half-written file.
#pragma once
#include "engine/mpqp.hpp"

#include <string>

namespace empcc {

struct PartitionFile {
    MpQP qp;  // the problem the partition solves (for laws and checks)
    Partition partition;
};

// Format from the extension: ".json" or ".bin"; anything else is an InputError.
void check_partition_path(const std::string& path);
void write_partition(const std::string& path, const MpQP& qp, const Partition& partition);
PartitionFile read_partition(const std::string& path);

}  // namespace empcc
