// The safety gate. Every reader calls check_spec() after parsing a header and
// before allocating anything sized by it.
#pragma once

#include <cstdint>
#include <string>

#include "volio/error.h"
#include "volio/volume.h"

namespace volio {

struct Limits {
    std::uint64_t max_axis = std::uint64_t{1} << 20;  // voxels along x, y or z
    std::uint64_t max_total_bytes = default_max_total_bytes();  // all frames together
    std::uint32_t max_channels = 256;
    std::uint64_t max_frames = 65536;
    // Header text (AVF and later text formats): whole header and one line.
    std::uint64_t max_header_bytes = std::uint64_t{1} << 20;
    // The caller reads the header only and allocates no voxel (volio info): the
    // volume's total size is not held against max_total_bytes. Every other check
    // stays (zero or oversized axes, overflow, counts, what the file can hold), as
    // do the bounds on what reading a header allocates (icons, a whole file read
    // into memory).
    bool header_only = false;

    // min(32 GiB, half of physical RAM)
    static std::uint64_t default_max_total_bytes();
};

// What the file can back up: bytes the voxels may occupy in the source, and
// whether they are stored compressed (then a ratio check applies instead).
struct Evidence {
    std::uint64_t available_bytes = 0;  // bytes of the source left for voxel data
    bool compressed = false;
    std::uint64_t data_offset = 0;      // where the voxel data starts (for messages)
};

// Checked arithmetic: false on overflow.
bool checked_mul(std::uint64_t a, std::uint64_t b, std::uint64_t& out);
bool checked_add(std::uint64_t a, std::uint64_t b, std::uint64_t& out);

// Rejects zero or oversized axes, too many channels or frames, totals past
// max_total_bytes (unless header_only), and declared sizes the source cannot
// hold. Messages name the limit and how to raise it (`--max-memory`).
Status check_spec(const Spec& spec, const Limits& limits, const Evidence& evidence,
                  const std::string& file, std::uint64_t header_offset = 0);

// The memory part of check_spec alone, whatever header_only says: all frames
// together against max_total_bytes (limit_exceeded, the message as the gate's).
// What `volio info` reports of a volume that reading it in full would refuse.
Status check_memory(const Spec& spec, const Limits& limits, const std::string& file,
                    std::uint64_t header_offset = 0);

}  // namespace volio
