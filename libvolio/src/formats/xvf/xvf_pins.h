// Binary XVF transfer functions: the type-1 pin list (spec/TF.md §3) and the
// type-0 planar RGBA table. No file access here: bytes in, model out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "volio/tf.h"

namespace volio::xvf {

inline constexpr std::size_t kPinFloats = 9;
inline constexpr std::size_t kPinBytes = kPinFloats * 4;

// Counts (custom points, discrete colours) a float32 holds exactly.
inline constexpr std::uint32_t kMaxExactCount = std::uint32_t{1} << 24;

// Pin kinds (TF.md §3).
enum PinKind : int {
    kPinColor = 0,
    kPinPeak = 1,
    kPinRamp = 2,
    kPinBell = 3,
    kPinBlank = 4,
    kPinCustom = 5,
    kPinCustomPoint = 6,
    kPinSettings = 7,
    kPinEnd = -1,
};

// True when a pin list holds the colour pins, settings and widgets of `tf`
// exactly and within TF.md's rules (colour components in [0, 1], counts up to
// 2^24). The table and the names are not part of a pin list.
bool pins_hold(const TransferFunction& tf);

// Appends the pin list of `tf` (settings, colour pins, widgets, terminator):
// exactly TF.md §3, whatever the values.
void encode_pins(const TransferFunction& tf, std::vector<std::byte>& out);

// Reads a pin list one pin at a time (the reader streams it from the file).
class PinDecoder {
public:
    // strict: colour components must lie in [0, 1] (TF.md's rule for the
    // header's pin lists); the trailing section's lists are read without it.
    explicit PinDecoder(bool strict) : strict_(strict) {}
    // One pin of kPinBytes bytes. Returns the reason when it is malformed.
    std::optional<std::string> feed(const std::byte* pin);
    // The terminator has been seen.
    bool done() const { return done_; }
    // Replaces the colour pins, settings and widgets of `tf` by what was read
    // (widget names empty; the table and the name are left alone).
    void apply(TransferFunction& tf) const;
    std::size_t pins_read() const { return count_; }

private:
    bool strict_;
    bool done_ = false;
    bool settings_seen_ = false;
    std::size_t count_ = 0;
    std::uint64_t points_left_ = 0;  // kind-6 pins still owed to the last custom widget
    TransferFunction tf_;
};

// A whole pin list in a buffer, which must end with its terminator. On failure
// returns the reason and sets bad_offset to the offending pin's offset.
std::optional<std::string> decode_pins(std::span<const std::byte> data, bool strict,
                                       TransferFunction& tf, std::size_t& bad_offset);

// Entries of a type-0 table for a bytes-per-channel value: 256 (8-bit and
// float data) or 4096 (16-bit data).
std::size_t table_entries(std::size_t bytes_per_channel);

// Appends the planar table (N red, N green, N blue, N alpha) of `tf`: its own
// table when it has exactly `entries` entries, else `tf` baked to that size.
void encode_table(const TransferFunction& tf, std::size_t entries, std::vector<std::byte>& out);

// Planar 4*N bytes -> the model's interleaved RGBA table.
std::vector<std::uint8_t> decode_table(std::span<const std::byte> planar);

}  // namespace volio::xvf
