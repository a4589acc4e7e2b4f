// Canonical headerless dump: every frame in the model's layout, little-endian.
// For checksums and for tools that take raw bytes. (Reading raw `.dat` with
// stated or guessed dimensions is a separate reader.)
#include <vector>

#include "codecs/endian.h"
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
    .description = "headerless canonical dump: x fastest, then y, z, time; channels interleaved; little-endian",
    .extensions = {"raw"},
    .sniff = nullptr,
    .make_reader = nullptr,
    .make_writer = make_raw_writer,
    .holds = "anything (write only; no header, so nothing but the bytes)",
};

}  // namespace volio
