#include <array>

#include "codecs/endian.h"
#include "formats/rvf/rvf.h"

namespace volio::rvf {

namespace {

class RvfWriter final : public Writer {
public:
    Status accepts(const Spec& s) const override {
        auto no = [](std::string msg) {
            return Status(make_error(Errc::unsupported, "", std::nullopt, std::move(msg)));
        };
        if (s.type != SampleType::u8)
            return no(std::string("RVF holds uint8 samples only, the volume is ") +
                      sample_type_name(s.type) + ": convert with --type uint8 (and --range MIN MAX)");
        if (s.channels.size() != 1)
            return no("RVF holds one channel, the volume has " + std::to_string(s.channels.size()) +
                      ": pick one with --channel N");
        if (s.frames != 1)
            return no("RVF holds one time step, the volume has " + std::to_string(s.frames) +
                      ": pick one with --frame N");
        for (auto d : s.dims)
            if (d > kMaxSide)
                return no("RVF holds at most 65535 voxels per side, the volume is " +
                          std::to_string(s.dims[0]) + "x" + std::to_string(s.dims[1]) + "x" +
                          std::to_string(s.dims[2]) + ": write a format without that limit (.avf, .raw)");
        return Status::success();
    }

    std::vector<std::string> drops(const Spec& s) const override { return unkept(s, 0); }

    Status write(const Volume& v, Sink& out) override {
        VOLIO_TRY(accepts(v.spec));
        std::array<std::byte, kHeaderBytes> h{};
        for (int a = 0; a < 3; ++a)
            endian::store_be16(h.data() + 2 * a, static_cast<std::uint16_t>(v.spec.dims[a]));
        VOLIO_TRY(out.write(h));
        return out.write(v.frames[0].bytes());
    }
};

}  // namespace

std::unique_ptr<Writer> make_writer() { return std::make_unique<RvfWriter>(); }

}  // namespace volio::rvf
