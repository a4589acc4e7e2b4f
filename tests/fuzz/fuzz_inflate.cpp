// The streaming decoders every compressed format reads through (Nrrd gzip and
// bzip2, .nii.gz, MetaImage's zlib): the first byte picks gzip, bzip2 or zlib,
// the next two the decoded size asked for; the rest is the stream. It is read
// in uneven pieces, then once more to its end under a cap; whatever decodes
// must compress and decode back to the same bytes.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codecs/deflate_stream.h"
#include "codecs/inflate_stream.h"
#include "harness.h"

namespace {

using volio::codecs::Compression;
using volio::fuzz::check;

constexpr Compression kinds[] = {Compression::gzip, Compression::bzip2, Compression::zlib};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 3) return 0;
    const Compression c = kinds[data[0] % 3];
    const std::size_t want = (std::size_t{data[1]} << 8) | data[2];
    const auto stream = volio::fuzz::bytes(data + 3, size - 3);
    auto src = volio::memory_source(stream);

    if (data[0] / 3 % 2) {
        if (auto dec = volio::codecs::open_inflate(c, *src, 0, want); dec.ok())
            (void)(*dec)->read_to_end(want + 4096, "<fuzz>", "(fuzz cap)");
        return 0;
    }
    // Uneven pieces: 1, 2, 3, ... bytes, as readers of slices ask.
    std::vector<std::byte> out(want);
    bool whole = false;
    if (auto dec = volio::codecs::open_inflate(c, *src, 0, want); dec.ok()) {
        std::size_t at = 0, piece = 1;
        bool ok = true;
        while (ok && at < want) {
            const std::size_t n = piece < want - at ? piece : want - at;
            ok = (*dec)->read(std::span<std::byte>(out).subspan(at, n)).ok();
            at += n;
            ++piece;
        }
        whole = ok;
        if (ok) (void)(*dec)->has_surplus();
    }
    if (!whole) return 0;

    volio::MemorySink sink;
    auto enc = volio::codecs::make_compressor(c, sink);
    check(enc->write(out).ok() && enc->finish().ok(), "decoded bytes do not compress");
    auto again = volio::memory_source(sink.data());
    auto dec = volio::codecs::open_inflate(c, *again, 0, want);
    check(dec.ok(), "compressed bytes do not open");
    std::vector<std::byte> back(want);
    check((*dec)->read(back).ok(), "compressed bytes do not decode");
    check(back == out, "round trip changed the bytes");
    return 0;
}
