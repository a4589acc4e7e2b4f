#include <array>

#include "codecs/endian.h"
#include "formats/rvf/rvf.h"

namespace volio::rvf {

namespace {

class RvfReader final : public Reader {
public:
    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        std::array<std::byte, kHeaderBytes> h{};
        if (src.size() < kHeaderBytes)
            return src.error(Errc::corrupt, 0,
                             "file has " + std::to_string(src.size()) +
                                 " bytes; an RVF header needs 6 (width, height, slices)");
        VOLIO_TRY(src.read_exact(0, h, "RVF header"));
        Spec s;
        s.dims = {endian::load_be16(h.data()), endian::load_be16(h.data() + 2),
                  endian::load_be16(h.data() + 4)};
        s.type = SampleType::u8;
        s.set_channels(1);
        s.reset_ranges();
        VOLIO_TRY(check_spec(s, limits, {src.size() - kHeaderBytes, false, kHeaderBytes}, src.name()));
        std::uint64_t end = kHeaderBytes + s.bytes_per_frame();
        if (end < src.size())
            note("trailing-bytes", end,
                 std::to_string(src.size() - end) + " bytes after the voxel data are ignored");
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
        if (frame != 0 || z0 > z1 || z1 > spec_.dims[2] || out.size() != (z1 - z0) * slice)
            return src_->error(Errc::internal, 0, "RVF: bad frame or slice range");
        return src_->read_exact(kHeaderBytes + z0 * slice, out, "voxel data");
    }

private:
    const Source* src_ = nullptr;
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<RvfReader>(); }

}  // namespace volio::rvf
