#include <string_view>

#include "formats/metaimage/metaimage.h"

namespace volio {

namespace {
// No magic: the text starts with a MetaIO key and has "NDims =" and
// "ElementDataFile =" lines (each at a line start).
int sniff_metaimage(std::span<const std::byte> head, std::uint64_t) {
    std::string_view t(reinterpret_cast<const char*>(head.data()), head.size());
    auto line_starts_with = [&](std::string_view key) {
        for (std::size_t p = 0; p < t.size();) {
            if (t.compare(p, key.size(), key) == 0) {
                std::size_t q = p + key.size();
                while (q < t.size() && t[q] == ' ') ++q;
                if (q < t.size() && t[q] == '=') return true;
            }
            p = t.find('\n', p);
            if (p == std::string_view::npos) break;
            ++p;
        }
        return false;
    };
    static const std::string_view firsts[] = {"ObjectType", "NDims", "Comment", "ObjectSubType", "TransformType", "Name"};
    bool first = false;
    for (auto k : firsts) first |= t.substr(0, k.size()) == k;
    if (!first || !line_starts_with("NDims")) return 0;
    return line_starts_with("ElementDataFile") ? 90 : 40;
}
}  // namespace

extern const FormatInfo metaimage_format{
    .name = "metaimage",
    .description = "ITK MetaImage (.mha with LOCAL data, .mhd with data files; raw or zlib)",
    .extensions = {"mha", "mhd"},
    .sniff = sniff_metaimage,
    .make_reader = metaimage::make_reader,
    .make_writer = metaimage::make_writer,
    .holds = "every volio sample type; channels, x, y, z, time; spacing, position, orientation (LPS), "
             "AnatomicalOrientation and other fields as metadata",
    .write_options = {
        {"compress", "1|0", "zlib-compress the data (CompressedData = True; default 0)"},
    },
    .read_options = {
        {"allow-external-data", "1|0", "data files outside the header's folder (--allow-external-data)"},
    },
};

}  // namespace volio
