// Image-stack reader: each slice is one image opened with the OIIO reader of
// its extension (or, from memory, of its magic number) and nothing else: OIIO
// would otherwise try every reader it has on a file that fails its own.
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <optional>
#include <vector>

#include "formats/imagestack/imagestack.h"
#include "io/numbered_series.h"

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

// One image, open: the OIIO input and, for memory, the proxy it reads from.
struct Image {
    std::unique_ptr<OIIO::Filesystem::IOMemReader> proxy;
    std::unique_ptr<OIIO::ImageInput> in;
    Layout layout;
    bool more_subimages = false;
};

std::string take_oiio_error(const OIIO::ImageInput* in) {
    std::string e = in && in->has_error() ? in->geterror() : std::string();
    std::string g = OIIO::geterror();
    if (e.empty()) e = g;
    if (e.empty()) e = "no reason given";
    while (!e.empty() && (e.back() == '\n' || e.back() == '.')) e.pop_back();
    return e;
}

// `file` non-empty: read it from disk; else from `mem`, named `name`.
Result<Image> open_image(const std::string& file, std::span<const std::byte> mem, std::string_view format,
                         const std::string& name, const Limits& limits) {
    Image img;
    img.in = OIIO::ImageInput::create(std::string(format));
    if (!img.in)
        return make_error(Errc::unsupported, name, std::nullopt,
                          "this OpenImageIO has no " + std::string(format) + " reader (" + take_oiio_error(nullptr) + ")");
    std::string open_name = file;
    if (file.empty()) {
        if (!img.in->supports("ioproxy"))
            return make_error(Errc::unsupported, name, std::nullopt,
                              "OpenImageIO reads " + std::string(format) + " from files only");
        img.proxy = std::make_unique<OIIO::Filesystem::IOMemReader>(mem.data(), mem.size());
        img.in->set_ioproxy(img.proxy.get());
        open_name = "memory." + std::string(format);
    }
    // Stored values as they are: no premultiplied alpha (TGA, PNG would associate it).
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    OIIO::ImageSpec spec;
    if (!img.in->open(open_name, spec, config))
        return make_error(Errc::corrupt, name, std::nullopt,
                          "not a readable " + std::string(format) + " image: " + take_oiio_error(img.in.get()));
    if (spec.depth != 1)
        return make_error(Errc::unsupported, name, std::nullopt,
                          "a 3-D image (depth " + std::to_string(spec.depth) + "); image stacks take 2-D slices");
    if (spec.width <= 0 || spec.height <= 0 || static_cast<std::uint64_t>(spec.width) > limits.max_axis ||
        static_cast<std::uint64_t>(spec.height) > limits.max_axis)
        return make_error(Errc::limit_exceeded, name, std::nullopt,
                          "image of " + std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                              " pixels, outside 1.." + std::to_string(limits.max_axis) + " per axis");
    if (spec.nchannels < 1 || spec.nchannels > 4)
        return make_error(Errc::unsupported, name, std::nullopt,
                          std::to_string(spec.nchannels) + " channels; image stacks take 1 to 4");
    Layout& l = img.layout;
    l.width = static_cast<std::uint64_t>(spec.width);
    l.height = static_cast<std::uint64_t>(spec.height);
    l.channels = static_cast<std::uint32_t>(spec.nchannels);
    l.format = std::string(format);
    if (spec.format == OIIO::TypeDesc::UINT8) l.type = SampleType::u8;
    else if (spec.format == OIIO::TypeDesc::UINT16) l.type = SampleType::u16;
    else
        return make_error(Errc::unsupported, name, std::nullopt,
                          std::string("samples of type ") + spec.format.c_str() +
                              "; image stacks take 8- or 16-bit unsigned integer images");
    img.more_subimages = img.in->seek_subimage(1, 0);
    if (img.more_subimages) {
        if (!img.in->seek_subimage(0, 0))
            return make_error(Errc::corrupt, name, std::nullopt, "cannot return to the first image: " +
                                                                      take_oiio_error(img.in.get()));
    } else {
        (void)take_oiio_error(img.in.get());  // seeking past the last image set an error: clear it
    }
    return img;
}

class ImageStackReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options) {
            if (k != "single-file") continue;
            if (v == "yes" || v == "1" || v == "true") single_file_ = true;
            else if (v == "no" || v == "0" || v == "false") single_file_ = false;
            else return make_error(Errc::usage, "", std::nullopt, "single-file takes yes or no, not '" + v + "'");
        }
        return Status::success();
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
            if (!single_file_) {
                auto s = series::from_member(src.path(), limits.max_axis);
                if (!s) return s.take_error();
                if (s->files.size() > 1) {
                    note("series-from-member", std::nullopt,
                         "read " + std::to_string(s->files.size()) + " slices, " + s->how +
                             " (--read-option single-file=yes reads only this file)");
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
        auto s = series::is_pattern(path) ? series::from_pattern(path, limits.max_axis)
                                          : series::from_folder(path, takes_extension, limits.max_axis);
        if (!s) return s.take_error();
        return open_series(*s, limits);
    }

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
            const OIIO::TypeDesc t = layout_.type == SampleType::u8 ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::UINT16;
            if (!img->in->read_image(0, 0, 0, static_cast<int>(layout_.channels), t, dst))
                return make_error(Errc::corrupt, name, std::nullopt,
                                  "cannot decode the image: " + take_oiio_error(img->in.get()));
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
    bool single_file_ = false;
    bool warned_subimages_ = false;
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<ImageStackReader>(); }

}  // namespace volio::imagestack
