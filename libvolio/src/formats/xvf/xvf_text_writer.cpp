// Text XVF writer: Virvo's VERSION 4.0 layout (saveXVFFile), line for line,
// with shortest round-trip numbers. spec/XVF-text.md is the normative description.
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <variant>

#include "codecs/endian.h"
#include "codecs/rle.h"
#include "formats/xvf/xvf.h"
#include "tf/virvo_widgets.h"

namespace volio::xvf {

namespace {

using virvo_tf::format_double;

// Virvo prints sizes with %d of an int32.
constexpr std::uint64_t kMaxInt32 = 0x7fffffff;

// The value in mapped units that reads back (RANGE -> sample units, as the
// reader converts it) as exactly `sample`: of the doubles near the computed
// one that do, the one with the shortest text (what Virvo wrote, on a re-write).
double range_to_mapped(double sample, const Range& mapped, double type_max) {
    const double span = mapped.max - mapped.min;
    const double v = mapped.min + sample * span / type_max;
    const double k = type_max / span;
    if (!std::isfinite(v)) return v;
    double best = v;
    std::size_t best_len = 0;
    bool found = false;
    auto consider = [&](double c) {
        if ((c - mapped.min) * k != sample) return;
        const std::size_t len = format_double(c).size();
        if (!found || len < best_len) {
            best = c;
            best_len = len;
            found = true;
        }
    };
    consider(v);
    double up = v, down = v;
    for (int i = 0; i < 16; ++i) {
        up = std::nextafter(up, std::numeric_limits<double>::infinity());
        down = std::nextafter(down, -std::numeric_limits<double>::infinity());
        consider(up);
        consider(down);
    }
    return best;
}

std::string channel_token(const std::string& name) { return virvo_tf::widget_token(name); }

bool finite(std::initializer_list<double> v) {
    for (double x : v)
        if (!std::isfinite(x)) return false;
    return true;
}

bool finite(const Rgb& c) { return finite({c.r, c.g, c.b}); }

// Every parameter of the TF can be written as a number Virvo reads.
bool finite(const TransferFunction& tf) {
    for (const auto& p : tf.colors)
        if (!finite({p.pos}) || !finite(p.color)) return false;
    for (const auto& nw : tf.widgets) {
        bool ok = std::visit(
            [](const auto& w) {
                using W = std::decay_t<decltype(w)>;
                if constexpr (std::is_same_v<W, Peak>)
                    return finite({w.pos, w.top, w.bottom, w.opacity}) && (!w.color || finite(*w.color));
                else if constexpr (std::is_same_v<W, Ramp>)
                    return finite({w.pos, w.width, w.opacity});
                else if constexpr (std::is_same_v<W, Bell>)
                    return finite({w.pos, w.width, w.peak}) && (!w.color || finite(*w.color));
                else if constexpr (std::is_same_v<W, Blank>)
                    return finite({w.pos, w.width});
                else {
                    if (!finite({w.pos, w.width})) return false;
                    for (const auto& pt : w.points)
                        if (!finite({pt.x, pt.opacity})) return false;
                    return true;
                }
            },
            nw.widget);
        if (!ok) return false;
    }
    return true;
}

class XvfTextWriter final : public Writer {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [key, value] : options) {
            if (key == "compression") {
                if (value == "rle") rle_ = true;
                else if (value == "none") rle_ = false;
                else
                    return make_error(Errc::usage, "", std::nullopt,
                                      "text XVF compression is 'rle' or 'none', not '" + value + "'");
            } else if (key == "flavor") {
                if (value != "virvo")
                    return make_error(Errc::usage, "", std::nullopt,
                                      "the text XVF writer writes flavor 'virvo', not '" + value + "'");
            } else {
                return make_error(Errc::usage, "", std::nullopt,
                                  "text XVF takes the options compression and flavor, not '" + key + "'");
            }
        }
        return Status::success();
    }

    // Virvo's keywords have no orientation, rescale, window or metadata, one
    // MINMAX/RANGE for all channels, and no names for TF widgets.
    std::vector<std::string> drops(const Spec& s) const override {
        auto out = unkept(s, keeps_spacing | keeps_position | keeps_frame_duration | keeps_ranges |
                                 keeps_channel_names | keeps_transfer_functions | keeps_icon);
        for (const auto& c : s.channels)
            if (c.range != s.channels[0].range || c.mapped != s.channels[0].mapped) {
                out.push_back("per-channel ranges (text XVF keeps channel 0's for all)");
                break;
            }
        return out;
    }

    Status accepts(const Spec& s) const override {
        auto no = [](std::string msg) {
            return Status(make_error(Errc::unsupported, "", std::nullopt, std::move(msg)));
        };
        if (s.type != SampleType::u8 && s.type != SampleType::u16 && s.type != SampleType::f32)
            return no(std::string("XVF holds uint8, uint16 and float32 samples, the volume is ") +
                      sample_type_name(s.type) + ": convert with --type uint16 (or uint8, float32)");
        for (auto d : s.dims)
            if (d > kMaxInt32)
                return no("XVF (Virvo) holds at most 2147483647 voxels per side, the volume is " +
                          std::to_string(s.dims[0]) + "x" + std::to_string(s.dims[1]) + "x" +
                          std::to_string(s.dims[2]));
        if (s.frames > kMaxInt32)
            return no("XVF (Virvo) holds at most 2147483647 time steps: pick fewer with --frame");
        if (s.channels.empty()) return no("the volume has no channels");
        for (std::size_t i = 0; i < s.transfer_functions.size(); ++i)
            if (s.transfer_functions[i].is_table())
                return no("transfer function " + std::to_string(i) +
                          " is a lookup table, which text XVF (Virvo widget lines) cannot hold: "
                          "drop it with --tf-clear, or write binary XVF");
        const Channel& c0 = s.channels[0];
        if (!finite({s.spacing[0], s.spacing[1], s.spacing[2], s.position[0], s.position[1], s.position[2],
                     s.frame_duration, c0.mapped.min, c0.mapped.max, c0.range.min, c0.range.max}))
            return no("spacing, position, time step and channel 0's ranges must be finite numbers in XVF");
        for (std::size_t i = 0; i < s.transfer_functions.size(); ++i)
            if (!finite(s.transfer_functions[i]))
                return no("transfer function " + std::to_string(i) + " has a parameter that is not a finite number");
        if (s.icon.size > 0 && s.icon.rgba.size() != std::uint64_t{s.icon.size} * s.icon.size * 4)
            return no("the icon has " + std::to_string(s.icon.rgba.size()) + " bytes, not " +
                      std::to_string(s.icon.size) + " x " + std::to_string(s.icon.size) + " x 4");
        return Status::success();
    }

    Status write(const Volume& v, Sink& out) override {
        VOLIO_TRY(accepts(v.spec));
        const Spec& s = v.spec;
        const Channel& c0 = s.channels[0];
        const bool flt = is_float(s.type);
        // The channel-0 domain of the TFs (mapped units; float data: the value range).
        Range rng = c0.range;
        if (!flt) {
            const double tmax = natural_range(s.type).second;
            if (c0.mapped.max != c0.mapped.min)
                rng = Range{range_to_mapped(c0.range.min, c0.mapped, tmax),
                            range_to_mapped(c0.range.max, c0.mapped, tmax)};
            else
                rng = c0.mapped;
        }
        std::string h;
        h += "XVF\n";
        h += "VERSION 4.0\n";
        h += "VOXELS " + std::to_string(s.dims[0]) + " " + std::to_string(s.dims[1]) + " " +
             std::to_string(s.dims[2]) + "\n";
        h += "TIMESTEPS " + std::to_string(s.frames) + "\n";
        h += "BPC " + std::to_string(sample_size(s.type)) + "\n";
        h += "CHANNELS " + std::to_string(s.channels.size()) + "\n";
        h += "DIST " + format_double(s.spacing[0]) + " " + format_double(s.spacing[1]) + " " +
             format_double(s.spacing[2]) + "\n";
        h += std::string("ENDIAN ") + (endian::host_is_little ? "LITTLE" : "BIG") + "\n";
        h += "DTIME " + format_double(s.frame_duration) + "\n";
        const std::string minmax = format_double(c0.mapped.min) + " " + format_double(c0.mapped.max);
        h += "MINMAX " + minmax + "\n";
        h += "ZOOMRANGE " + minmax + "\n";
        h += "RANGE " + format_double(rng.min) + " " + format_double(rng.max) + "\n";
        h += "POS " + format_double(s.position[0]) + " " + format_double(s.position[1]) + " " +
             format_double(s.position[2]) + "\n";
        h += "CHANNELNAMES";
        for (const auto& ch : s.channels) {
            h += ' ';
            h += channel_token(ch.name);
        }
        h += "\n";
        for (std::size_t i = 0; i < s.transfer_functions.size(); ++i) {
            // TF i belongs to channel i (Virvo: "each channel has its own"), else to channel 0.
            const Channel& ch = s.channels[i < s.channels.size() ? i : 0];
            virvo_tf::Domain d{flt ? ch.range.min : ch.mapped.min, flt ? ch.range.max : ch.mapped.max};
            h += "TF " + std::to_string(i) + "\n";
            h += virvo_tf::format_widgets(s.transfer_functions[i], d);
        }
        if (s.icon.size > 0) {
            h += "ICON " + std::to_string(s.icon.size) + " " + std::to_string(s.icon.size) + "\n";
            VOLIO_TRY(out.write(h));
            h.clear();
            auto icon = std::as_bytes(std::span<const std::uint8_t>(s.icon.rgba));
            VOLIO_TRY(write_block(out, icon, 4, true));
        }
        h += "VOXELDATA\n";
        VOLIO_TRY(out.write(h));
        for (std::uint64_t f = 0; f < s.frames; ++f)
            VOLIO_TRY(write_block(out, v.frames[f].bytes(), s.bytes_per_voxel(), rle_));
        return Status::success();
    }

private:
    // u64 BE length, then the RLE bytes; or 0 and the raw bytes when RLE is
    // off or longer than raw (Virvo's rule: RLE when not longer, so a tie is
    // RLE). Samples are in host order, which ENDIAN names. A block of more
    // than a part into a seekable output is streamed a part at a time
    // (rle::encode_streamed: the bytes of the whole encoding) with its length
    // written last, so its code is never held whole.
    static Status write_block(Sink& out, std::span<const std::byte> raw, std::size_t symbol, bool rle) {
        std::array<std::byte, 8> len{};
        if (rle && !raw.empty() && out.seekable() && raw.size() > rle::kPartBytes) {
            const std::uint64_t len_at = out.written();
            VOLIO_TRY(out.write(len));  // 0 for now: raw if the code turns out longer
            Status wrote;
            auto n = rle::encode_streamed(raw, symbol, raw.size(), [&](std::span<const std::byte> piece) {
                wrote = out.write(piece);
                return wrote.ok();
            });
            if (!wrote) return wrote;
            if (n) {
                endian::store_be64(len.data(), *n);
                return out.overwrite(len_at, len);
            }
            VOLIO_TRY(out.truncate(len_at + len.size()));
            return out.write(raw);
        }
        if (rle && !raw.empty()) {
            if (auto enc = rle::encode(raw, symbol, raw.size())) {
                endian::store_be64(len.data(), enc->size());
                VOLIO_TRY(out.write(len));
                return out.write(*enc);
            }
        }
        endian::store_be64(len.data(), 0);
        VOLIO_TRY(out.write(len));
        return out.write(raw);
    }

    bool rle_ = true;
};

}  // namespace

std::unique_ptr<Writer> make_text_writer() { return std::make_unique<XvfTextWriter>(); }

}  // namespace volio::xvf
