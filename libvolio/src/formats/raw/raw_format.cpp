// Canonical headerless dump: every frame in the model's layout, little-endian.
// For checksums and for tools that take raw bytes. The reader (raw_reader.cpp)
// takes a stated layout or guesses one (raw_guess.cpp).
#include <vector>

#include "codecs/endian.h"
#include "formats/raw/raw.h"
#include "volio/format.h"

namespace volio {

namespace {

class RawWriter final : public Writer {
public:
    Status accepts(const Spec&) const override { return Status::success(); }

    std::vector<std::string> drops(const Spec& s) const override { return unkept(s, 0); }

    Status write(const Volume& v, Sink& out) override {
        const std::size_t ss = sample_size(v.spec.type);
        for (const auto& f : v.frames) {
            if (endian::host_is_little || ss == 1) {
                VOLIO_TRY(out.write(f.bytes()));
            } else {
                std::vector<std::byte> tmp(f.bytes().begin(), f.bytes().end());
                endian::host_to_little(tmp, ss);
                VOLIO_TRY(out.write(tmp));
            }
        }
        return Status::success();
    }
};

std::unique_ptr<Writer> make_raw_writer() { return std::make_unique<RawWriter>(); }

}  // namespace

extern const FormatInfo raw_format{
    .name = "raw",
    .description = "headerless voxels: x fastest, then y, z, time; channels interleaved; little-endian "
                   "unless stated (read with --raw WxHxD[xT]:TYPE[:cN][:big|little][:skipN] or a size guess)",
    .extensions = {"raw", "dat"},
    // No content sniffer: any bytes are "raw", so raw is only ever chosen by the
    // extension (.raw, .dat), --format raw or --raw, never over a real format.
    .sniff = nullptr,
    .make_reader = raw::make_reader,
    .make_writer = make_raw_writer,
    .holds = "anything (no header, so nothing but the bytes; reading needs the layout stated or guessed)",
    .read_options = {
        {"raw", "WxHxD[xT]:TYPE[:cN][:big|little][:skipN]", "the layout of the file, instead of a guess from its size (--raw)"},
    },
};

}  // namespace volio
