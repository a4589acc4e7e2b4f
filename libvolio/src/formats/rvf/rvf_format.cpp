#include "codecs/endian.h"
#include "formats/rvf/rvf.h"

namespace volio {

namespace {
// RVF has no magic: it looks like RVF when the size matches the header exactly.
int sniff_rvf(std::span<const std::byte> head, std::uint64_t size) {
    if (head.size() < rvf::kHeaderBytes) return 0;
    std::uint64_t w = endian::load_be16(head.data()), h = endian::load_be16(head.data() + 2),
                  s = endian::load_be16(head.data() + 4);
    if (w == 0 || h == 0 || s == 0) return 0;
    std::uint64_t need = rvf::kHeaderBytes + w * h * s;
    if (need == size) return 60;
    return need < size ? 10 : 0;
}
}  // namespace

extern const FormatInfo rvf_format{
    .name = "rvf",
    .description = "Virvo raw volume file (3 x u16 big-endian dims + 8-bit voxels)",
    .extensions = {"rvf"},
    .sniff = sniff_rvf,
    .make_reader = rvf::make_reader,
    .make_writer = rvf::make_writer,
    .holds = "uint8, 1 channel, 1 time step, sides <= 65535; no spacing or position",
};

}  // namespace volio
