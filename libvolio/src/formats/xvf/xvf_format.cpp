// One registry entry for both XVF flavours: the reader follows the content
// ("VIRVO-XVF" binary, "XVF" text), the writer the option flavor=binary|virvo.
#include <array>
#include <cstring>

#include "formats/xvf/xvf.h"

namespace volio {

namespace {

bool starts_with(std::span<const std::byte> head, std::string_view s) {
    return head.size() >= s.size() && std::memcmp(head.data(), s.data(), s.size()) == 0;
}

int sniff_xvf(std::span<const std::byte> head, std::uint64_t) {
    if (starts_with(head, std::string_view(xvf::kBinaryMagic, 9))) return 100;
    if (starts_with(head, "XVF")) return 90;
    return 0;
}

class XvfReader final : public Reader {
public:
    Result<Spec> open(const Source& src, const Limits& limits) override {
        std::array<std::byte, 9> head{};
        auto n = src.read_some(0, head);
        if (!n) return n.take_error();
        std::span<const std::byte> h(head.data(), *n);
        if (starts_with(h, std::string_view(xvf::kBinaryMagic, 9))) inner_ = xvf::make_binary_reader();
        else if (starts_with(h, "XVF")) inner_ = xvf::make_text_reader();
        else
            return src.error(Errc::unknown_format, 0,
                             "not an XVF file: it starts with neither \"VIRVO-XVF\" nor \"XVF\"");
        auto s = inner_->open(src, limits);
        take_notes();
        if (s) spec_ = *s;
        return s;
    }
    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        Status st = inner_->read_frame(frame, out);
        take_notes();
        return st;
    }
    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                       std::span<std::byte> out) override {
        Status st = inner_->read_slices(frame, z0, z1, out);
        take_notes();
        return st;
    }
    bool random_access_slices(std::uint64_t frame) const override { return inner_->random_access_slices(frame); }
    Status read_slice_list(std::uint64_t frame, std::span<const std::uint64_t> zs,
                           std::span<std::byte> out) override {
        Status st = inner_->read_slice_list(frame, zs, out);
        take_notes();
        return st;
    }

private:
    void take_notes() {
        const auto& in = inner_->notes();
        for (; copied_ < in.size(); ++copied_) note(in[copied_].code, in[copied_].offset, in[copied_].message);
    }
    std::unique_ptr<Reader> inner_;
    std::size_t copied_ = 0;
};

class XvfWriter final : public Writer {
public:
    Status configure(const FormatOptions& options) override {
        FormatOptions rest;
        for (const auto& [k, v] : options) {
            if (k != "flavor") {
                rest.emplace_back(k, v);
                continue;
            }
            if (v == "binary") inner_ = xvf::make_binary_writer();
            else if (v == "virvo") inner_ = xvf::make_text_writer();
            else
                return make_error(Errc::usage, "", std::nullopt,
                                  "XVF flavor must be 'binary' (volio's default, the seed's VIRVO-XVF) "
                                  "or 'virvo' (DeskVOX's text XVF 4.0), not '" + v + "'");
        }
        return inner_->configure(rest);
    }
    Status accepts(const Spec& spec) const override { return inner_->accepts(spec); }
    Status write(const Volume& volume, Sink& out) override { return inner_->write(volume, out); }
    std::vector<std::string> drops(const Spec& spec) const override { return inner_->drops(spec); }

private:
    std::unique_ptr<Writer> inner_ = xvf::make_binary_writer();
};

std::unique_ptr<Reader> make_xvf_reader() { return std::make_unique<XvfReader>(); }
std::unique_ptr<Writer> make_xvf_writer() { return std::make_unique<XvfWriter>(); }

}  // namespace

extern const FormatInfo xvf_format{
    .name = "xvf",
    .description = "Virvo extended volume file: binary VIRVO-XVF (default) or DeskVOX text XVF "
                   "(--xvf-flavor virvo)",
    .extensions = {"xvf"},
    .sniff = sniff_xvf,
    .make_reader = make_xvf_reader,
    .make_writer = make_xvf_writer,
    .holds = "uint8, uint16, float32 (binary also int8/int16); any channels and time steps; spacing, "
             "position, time step, ranges, transfer functions, icon, channel names (binary: "
             "everything else in its key/value section)",
    .write_options = {
        {"flavor", "binary|virvo", "binary VIRVO-XVF (default, keeps everything) or DeskVOX's text XVF 4.0 (--xvf-flavor)"},
        {"compression", "rle|none", "Virvo RLE for the voxels (default rle; --no-compress gives none)"},
    },
};

}  // namespace volio
