// Image-stack reader: each slice is one image opened with the OIIO reader of
// its extension (or, from memory, of its magic number) and nothing else: OIIO
// would otherwise try every reader it has on a file that fails its own. OIIO
// itself is reached through its plugin (io/plugin.h).
#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>
#include <optional>
#include <vector>

#include "formats/imagestack/imagestack.h"
#include "io/numbered_series.h"
#include "io/plugin.h"
#include "oiio_plugin.h"

namespace volio::imagestack {

namespace {

struct Layout {
    std::uint64_t width = 0, height = 0;
    std::uint32_t channels = 0;
    SampleType type = SampleType::u8;
    std::string format;  // OIIO reader name

    std::string describe() const {
        std::string s = format;
        s += ' ';
        s += std::to_string(width);
        s += 'x';
        s += std::to_string(height);
        s += ", ";
        s += std::to_string(channels);
        s += channels == 1 ? " channel " : " channels ";
        s += sample_type_name(type);
        return s;
    }
    bool operator==(const Layout& o) const {
        return width == o.width && height == o.height && channels == o.channels && type == o.type;
    }
};

// The OpenImageIO plugin's entry points (plugins/oiio/oiio_plugin.h), loaded
// on first use: OIIO is never linked into volio.
using OiioInfo = volio_oiio_info;
using OpenFn = decltype(&volio_oiio_open);
using ReadFn = decltype(&volio_oiio_read_native);
using CloseFn = decltype(&volio_oiio_close);
constexpr int kU8 = VOLIO_OIIO_U8, kU16 = VOLIO_OIIO_U16;

struct Oiio {
    OpenFn open = nullptr;
    ReadFn read = nullptr;
    CloseFn close = nullptr;
};

Result<Oiio> oiio(const std::string& name) {
    Oiio f;
    std::string why;
    f.open = reinterpret_cast<OpenFn>(plugin::oiio_symbol("volio_oiio_open", why));
    if (f.open) f.read = reinterpret_cast<ReadFn>(plugin::oiio_symbol("volio_oiio_read_native", why));
    if (f.read) f.close = reinterpret_cast<CloseFn>(plugin::oiio_symbol("volio_oiio_close", why));
    if (!f.close) return make_error(Errc::unsupported, name, std::nullopt, "image stacks need OpenImageIO: " + why);
    return f;
}

// One image, open in the plugin (closed with the Image).
struct Image {
    std::unique_ptr<void, CloseFn> handle{nullptr, nullptr};
    ReadFn read = nullptr;
    Layout layout;
    bool more_subimages = false;
};

// What a decoder allocates as it opens, before volio sees the image's size:
// OpenImageIO's GIF reader makes its canvas (the logical screen, 4 bytes a
// pixel) in open(), so a 13-byte GIF claiming 65535 x 65535 would cost 16 GiB.
// The screen is checked against the limits first (the other formats allocate
// when read_image() fills volio's own buffer, sized after the gate).
Status check_canvas(std::span<const std::byte> head, std::string_view format, const std::string& name,
                    const Limits& limits) {
    if (format != "gif" || head.size() < 10) return Status::success();
    const auto u16 = [&](std::size_t i) {
        return std::to_integer<std::uint64_t>(head[i]) | std::to_integer<std::uint64_t>(head[i + 1]) << 8;
    };
    const std::uint64_t w = u16(6), h = u16(8);
    if (w > limits.max_axis || h > limits.max_axis || w * h * 4 > limits.max_total_bytes)
        return make_error(Errc::limit_exceeded, name, 6,
                          "GIF logical screen of " + std::to_string(w) + "x" + std::to_string(h) +
                              " pixels: its decoder's canvas would exceed the limits");
    return Status::success();
}

std::string printable_type(const std::string& t) {
    std::string out;
    for (char c : t) out += (c >= 0x20 && c < 0x7f) ? c : '?';
    return out;
}

// libpng allocates each ancillary chunk (tEXt, iCCP, unknown ones) at the
// length its header claims before it reads a byte of it, so 41 bytes claiming
// a 1.8 GB tEXt chunk cost 1.8 GB (fuzz_imagestack). Every chunk's length is
// checked against what the file holds after it first (a walk over the chunk
// headers: 8 bytes each, up to IEND).
Status check_png_chunks(const std::string& file, std::span<const std::byte> mem, std::string_view format,
                        const std::string& name) {
    if (format != "png") return Status::success();
    std::ifstream in;
    std::uint64_t size = mem.size();
    if (!file.empty()) {
        in.open(file, std::ios::binary | std::ios::ate);
        if (!in) return Status::success();  // OpenImageIO says why it cannot open it
        size = static_cast<std::uint64_t>(in.tellg());
    }
    auto header = [&](std::uint64_t at, std::array<std::byte, 8>& h) {
        if (at + 8 > size) return false;
        if (file.empty()) {
            std::copy_n(mem.begin() + static_cast<std::ptrdiff_t>(at), 8, h.begin());
            return true;
        }
        in.seekg(static_cast<std::streamoff>(at));
        return static_cast<bool>(in.read(reinterpret_cast<char*>(h.data()), 8));
    };
    std::array<std::byte, 8> h{};
    static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
    if (!header(0, h) || std::memcmp(h.data(), kSignature, 8) != 0) return Status::success();  // not PNG: OIIO says so
    for (std::uint64_t at = 8; header(at, h);) {  // after the 8-byte signature
        std::uint64_t len = 0;
        for (int i = 0; i < 4; ++i) len = len << 8 | std::to_integer<std::uint64_t>(h[static_cast<std::size_t>(i)]);
        const std::string type(reinterpret_cast<const char*>(h.data()) + 4, 4);
        const std::uint64_t left = size - at - 8;
        if (len > (std::uint64_t{1} << 31) - 1 || len + 4 > left)
            return make_error(Errc::corrupt, name, at,
                              "PNG chunk '" + printable_type(type) + "' claims " + std::to_string(len) +
                                  " bytes, the file holds " + std::to_string(left < 4 ? 0 : left - 4) + " after it");
        if (type == "IEND") break;
        at += 12 + len;
    }
    return Status::success();
}

// `file` non-empty: read it from disk; else from `mem`, named `name`.
Result<Image> open_image(const std::string& file, std::span<const std::byte> mem, std::string_view format,
                         const std::string& name, const Limits& limits) {
    std::array<std::byte, 16> head{};
    std::span<const std::byte> first = mem.first(std::min<std::size_t>(mem.size(), head.size()));
    if (!file.empty()) {
        std::ifstream in(file, std::ios::binary);
        in.read(reinterpret_cast<char*>(head.data()), head.size());
        first = std::span<const std::byte>(head).first(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
    }
    VOLIO_TRY(check_canvas(first, format, name, limits));
    VOLIO_TRY(check_png_chunks(file, mem, format, name));
    auto f = oiio(name);
    if (!f) return f.take_error();
    const std::string fmt(format);
    OiioInfo info{};
    int unsupported = 0;
    char err[512] = "";
    void* h = f->open(fmt.c_str(), file.empty() ? nullptr : file.c_str(), mem.data(), mem.size(), &info,
                      &unsupported, err, sizeof err);
    if (!h) return make_error(unsupported ? Errc::unsupported : Errc::corrupt, name, std::nullopt, err);
    Image img;
    img.handle = std::unique_ptr<void, CloseFn>(h, f->close);
    img.read = f->read;
    if (info.depth != 1)
        return make_error(Errc::unsupported, name, std::nullopt,
                          "a 3-D image (depth " + std::to_string(info.depth) + "); image stacks take 2-D slices");
    if (info.width <= 0 || info.height <= 0 || static_cast<std::uint64_t>(info.width) > limits.max_axis ||
        static_cast<std::uint64_t>(info.height) > limits.max_axis)
        return make_error(Errc::limit_exceeded, name, std::nullopt,
                          "image of " + std::to_string(info.width) + "x" + std::to_string(info.height) +
                              " pixels, outside 1.." + std::to_string(limits.max_axis) + " per axis");
    if (info.channels < 1 || info.channels > 4)
        return make_error(Errc::unsupported, name, std::nullopt,
                          std::to_string(info.channels) + " channels; image stacks take 1 to 4");
    Layout& l = img.layout;
    l.width = static_cast<std::uint64_t>(info.width);
    l.height = static_cast<std::uint64_t>(info.height);
    l.channels = static_cast<std::uint32_t>(info.channels);
    l.format = fmt;
    if (info.type == kU8) l.type = SampleType::u8;
    else if (info.type == kU16) l.type = SampleType::u16;
    else
        return make_error(Errc::unsupported, name, std::nullopt,
                          std::string("samples of type ") + info.type_name +
                              "; image stacks take 8- or 16-bit unsigned integer images");
    img.more_subimages = info.more_subimages != 0;
    return img;
}

class ImageStackReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        return series::series_of_option(options, series_of_);
    }

    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        files_.clear();
        limits_ = limits;
        if (!src.path().empty()) {
            std::string_view fmt = oiio_format_for_extension(series::extension_of(src.path()));
            if (fmt.empty()) {  // named otherwise: go by the content
                std::byte head[32]{};
                auto n = src.read_some(0, head);
                if (!n) return n.take_error();
                fmt = oiio_format_for_magic(std::span<const std::byte>(head, *n));
            }
            if (fmt.empty())
                return src.error(Errc::unknown_format, 0, "not an image format the image-stack reader takes");
            if (series_of_) {  // else a named file is that file
                auto s = series::from_member(src.path(), limits.max_axis);
                if (!s) return s.take_error();
                if (s->files.size() > 1) {
                    note("series-from-member", std::nullopt,
                         "read " + std::to_string(s->files.size()) + " slices, " + s->how +
                             " (--series-of)");
                    return open_series(*s, limits);
                }
            }
            series::Series one;
            one.files = {src.path()};
            one.how = "the single file";
            return open_series(one, limits);
        }
        // From memory: the magic number picks the reader.
        mem_ = src.memory();
        if (mem_.size() != src.size()) {
            // Not in memory after all: read it (bounded by the total-size limit).
            if (src.size() > limits.max_total_bytes)
                return src.error(Errc::limit_exceeded, 0, "image larger than the memory limit");
            owned_.resize(static_cast<std::size_t>(src.size()));
            VOLIO_TRY(src.read_exact(0, owned_, "image"));
            mem_ = owned_;
        }
        std::string_view fmt = oiio_format_for_magic(mem_.subspan(0, std::min<std::size_t>(mem_.size(), 32)));
        if (fmt.empty())
            return src.error(Errc::unknown_format, 0,
                             "no PNG, JPEG, BMP, SGI, GIF or WebP signature (TGA is read from .tga files only)");
        mem_format_ = std::string(fmt);
        auto img = open_image("", mem_, fmt, src.name(), limits);
        if (!img) return img.take_error();
        layout_ = img->layout;
        if (img->more_subimages) note("first-image-only", std::nullopt, "the file holds more images; slice 0 is the first");
        Spec s = make_spec(1);
        VOLIO_TRY(check_spec(s, limits, Evidence{mem_.size(), true, 0}, src.name()));
        spec_ = s;
        return s;
    }

    Result<Spec> open_path(const std::string& path, const Limits& limits) override {
        src_ = nullptr;
        files_.clear();
        limits_ = limits;
        auto s = series::from_pattern_or_folder(path, takes_extension, limits.max_axis);
        if (!s) return s.take_error();
        return open_series(*s, limits);
    }

    std::vector<std::string> input_files() const override { return files_; }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        return read_slices(frame, 0, spec_.dims[2], out);
    }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                       std::span<std::byte> out) override {
        const std::uint64_t slice = spec_.bytes_per_slice();
        const std::uint64_t depth = files_.empty() ? 1 : files_.size();
        if (frame != 0 || z0 > z1 || z1 > depth || out.size() != (z1 - z0) * slice || (files_.empty() && mem_format_.empty()))
            return make_error(Errc::internal, "", std::nullopt, "image stack: bad frame, slice range or buffer size");
        for (std::uint64_t z = z0; z < z1; ++z) {
            const std::string name = files_.empty() ? src_->name() : files_[z];
            auto img = files_.empty() ? open_image("", mem_, mem_format_, name, limits_)
                                      : open_image(files_[z], {}, layout_.format, name, limits_);
            if (!img) return img.take_error();
            if (!(img->layout == layout_))  // changed since open()
                return make_error(Errc::corrupt, name, std::nullopt,
                                  "changed since it was opened: now " + img->layout.describe() + ", was " +
                                      layout_.describe());
            std::byte* dst = out.data() + (z - z0) * slice;
            char err[512] = "";
            if (img->read(img->handle.get(), layout_.type == SampleType::u8 ? kU8 : kU16, dst, err, sizeof err) != 0)
                return make_error(Errc::corrupt, name, std::nullopt, err);
        }
        return Status::success();
    }

private:
    Spec make_spec(std::uint64_t depth) const {
        Spec s;
        s.dims = {layout_.width, layout_.height, depth};
        s.type = layout_.type;
        s.set_channels(layout_.channels);
        s.reset_ranges();
        s.compression = layout_.format;
        s.metadata.emplace_back("imagestack.format", layout_.format);
        return s;
    }

    Result<Spec> open_series(const series::Series& set, const Limits& limits) {
        std::uint64_t available = 0;
        std::string first_name;
        for (std::size_t i = 0; i < set.files.size(); ++i) {
            const std::string& file = set.files[i];
            std::string_view fmt = oiio_format_for_extension(series::extension_of(file));
            if (fmt.empty()) fmt = layout_.format.empty() ? std::string_view{} : std::string_view(layout_.format);
            if (fmt.empty()) {  // a member named without a known extension: its magic
                auto f = open_file(file);
                if (!f) return f.take_error();
                std::byte head[32]{};
                auto n = (*f)->read_some(0, head);
                if (!n) return n.take_error();
                fmt = oiio_format_for_magic(std::span<const std::byte>(head, *n));
                if (fmt.empty()) return (*f)->error(Errc::unknown_format, 0, "not an image the image-stack reader takes");
            }
            auto img = open_image(file, {}, fmt, file, limits);
            if (!img) return img.take_error();
            if (i == 0) {
                layout_ = img->layout;
                first_name = file;
            } else if (!(img->layout == layout_)) {
                return make_error(Errc::corrupt, file, std::nullopt,
                                  "slice " + std::to_string(i) + " is " + img->layout.describe() +
                                      ", the series' first slice '" + first_name + "' is " + layout_.describe() +
                                      " (slices must match)");
            }
            if (img->more_subimages && !warned_subimages_) {
                warned_subimages_ = true;
                note("first-image-only", std::nullopt, file + " holds more images; its first is the slice");
            }
            auto f = open_file(file);
            if (f) available += (*f)->size();
            files_.push_back(file);
        }
        Spec s = make_spec(files_.size());
        if (files_.size() > 1) {
            s.metadata.emplace_back("series.first", files_.front());
            s.metadata.emplace_back("series.count", std::to_string(files_.size()));
        }
        VOLIO_TRY(check_spec(s, limits, Evidence{available, true, 0}, first_name));
        spec_ = s;
        return s;
    }

    const Source* src_ = nullptr;
    std::vector<std::string> files_;  // empty: one image from memory
    std::span<const std::byte> mem_;
    std::vector<std::byte> owned_;
    std::string mem_format_;
    Layout layout_;
    Limits limits_;
    bool series_of_ = false;
    bool warned_subimages_ = false;
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<ImageStackReader>(); }

}  // namespace volio::imagestack
