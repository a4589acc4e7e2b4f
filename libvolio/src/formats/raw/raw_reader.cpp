// Raw reader: the layout as stated (`raw` option) or guessed from the size.
#include <optional>

#include "codecs/endian.h"
#include "formats/raw/raw.h"

namespace volio::raw {

namespace {

class RawReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options) {
            if (k != "raw") continue;
            auto l = parse_layout(v);
            if (!l) return l.take_error();
            stated_ = *l;
        }
        return Status::success();
    }

    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        Layout l;
        Spec s;
        if (stated_) {
            l = *stated_;
        } else {
            auto g = guess_layout(src.size(), src.name());
            if (!g) return g.take_error();
            l = g->layout;
            const std::string conf = std::string(confidence_word(g->confidence)) + " (" +
                                     std::to_string(static_cast<int>(g->confidence * 100 + 0.5)) + "%)";
            std::string msg = "no header: guessed " + l.text() + " from the size, " + g->why +
                              "; confidence " + conf;
            if (g->confidence < kLeastConfidence) {
                // Several layouts fit about equally well: a wrong one would be
                // a volume of the wrong shape and type that reads "fine".
                std::string alts;
                for (const auto& o : g->others) alts += (alts.empty() ? "" : ", ") + ("--raw " + o);
                return make_error(Errc::unknown_format, src.name(), std::nullopt,
                                  "headerless file of " + std::to_string(src.size()) +
                                     " bytes: the layout guessed from the size is not certain enough to use (" +
                                     l.text() + ", " + g->why + ": confidence " + conf +
                                     (alts.empty() ? std::string(")") : "; also possible: " + alts + ")") +
                                     "; state it, e.g. --raw " + l.text());
            }
            if (!g->others.empty()) {
                msg += "; also possible:";
                for (const auto& o : g->others) msg += " " + o;
            }
            note("raw-guessed", std::nullopt, msg + " (state the layout with --raw)");
            s.metadata.emplace_back("raw.guess", l.text());
            s.metadata.emplace_back("raw.confidence", conf);
        }
        if (l.channels > limits.max_channels)
            return src.error(Errc::limit_exceeded, 0,
                             "raw layout declares " + std::to_string(l.channels) + " channels, over the limit of " +
                                 std::to_string(limits.max_channels));
        s.dims = l.dims;
        s.frames = l.frames;
        s.type = l.type;
        s.set_channels(static_cast<std::uint32_t>(l.channels));
        s.reset_ranges();
        s.metadata.emplace_back("raw.layout", l.text());
        const std::uint64_t available = src.size() > l.skip ? src.size() - l.skip : 0;
        if (l.skip > src.size())
            return src.error(Errc::corrupt, 0,
                             "raw layout " + l.text() + " skips " + std::to_string(l.skip) +
                                 " bytes, the file has only " + std::to_string(src.size()));
        std::uint64_t need_all = 0;
        if (checked_mul(l.dims[0], l.dims[1], need_all) && checked_mul(need_all, l.dims[2], need_all) &&
            checked_mul(need_all, l.channels * sample_size(l.type), need_all) &&
            checked_mul(need_all, l.frames, need_all) && need_all > available)
            return src.error(Errc::corrupt, l.skip,
                             "raw layout " + l.text() + " needs " + std::to_string(need_all) + " bytes" +
                                 (l.skip ? " after the " + std::to_string(l.skip) + " skipped" : std::string()) +
                                 ", the file has only " + std::to_string(available) + " there");
        VOLIO_TRY(check_spec(s, limits, Evidence{available, false, l.skip}, src.name()));
        const std::uint64_t need = s.bytes_per_frame() * s.frames;
        if (available > need)
            note("trailing-bytes", l.skip + need,
                 std::to_string(available - need) + " bytes after the voxels the layout describes");
        layout_ = l;
        spec_ = s;
        return s;
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        return read_slices(frame, 0, spec_.dims[2], out);
    }

    bool random_access_slices(std::uint64_t) const override { return true; }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                       std::span<std::byte> out) override {
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (!src_ || frame >= spec_.frames || z0 > z1 || z1 > spec_.dims[2] || out.size() != (z1 - z0) * slice)
            return make_error(Errc::internal, src_ ? src_->name() : "", std::nullopt,
                              "raw: bad frame, slice range or buffer size");
        const std::uint64_t at = layout_.skip + frame * spec_.bytes_per_frame() + z0 * slice;
        VOLIO_TRY(src_->read_exact(at, out, "raw voxel data"));
        const std::size_t ss = sample_size(spec_.type);
        if (layout_.big_endian) endian::big_to_host(out, ss);
        else endian::little_to_host(out, ss);
        return Status::success();
    }

private:
    const Source* src_ = nullptr;
    std::optional<Layout> stated_;
    Layout layout_;
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<RawReader>(); }

}  // namespace volio::raw
