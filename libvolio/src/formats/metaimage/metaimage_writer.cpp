// Writing MetaImage as ITK writes it: ObjectType, NDims (3, or 4 with time
// steps), the byte order, CompressedData, TransformMatrix (row i: axis i),
// Offset (the first voxel), ElementSpacing, DimSize, the channels, ElementType,
// ElementDataFile last. .mha: LOCAL data after the header; .mhd: the data in
// NAME.raw (NAME.zraw compressed) beside it, data committed first, all or nothing.
#include <cctype>
#include <charconv>
#include <initializer_list>
#include <string_view>

#include "codecs/deflate_stream.h"
#include "codecs/endian.h"
#include "formats/metaimage/metaimage.h"
#include "io/atomic_file.h"
#include "io/commit_files.h"

namespace volio::metaimage {

namespace {

std::string num(double v) {
    char buf[40];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool is_mhd(const std::string& path) { return path.size() > 4 && lower(path.substr(path.size() - 4)) == ".mhd"; }

std::string base_name(const std::string& p) {
    auto s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

std::string one_line(std::string s) {
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    return s;
}

// Counts what passes through (the compressed size of a .mhd's data file).
class CountingSink final : public Sink {
public:
    explicit CountingSink(Sink& out) : out_(out) {}
    const std::string& name() const override { return out_.name(); }
    Status write(std::span<const std::byte> b) override {
        n_ += b.size();
        return out_.write(b);
    }
    using Sink::write;
    std::uint64_t written() const override { return n_; }

private:
    Sink& out_;
    std::uint64_t n_ = 0;
};

constexpr int kSizeWidth = 20;  // a CompressedDataSize placeholder, filled in afterwards

class MetaImageWriter final : public Writer {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options) {
            if (k == "compress") {
                const auto f = option_flag(v);
                if (!f) return make_error(Errc::usage, "", std::nullopt, "MetaImage option compress takes 1 or 0, not '" + v + "'");
                compress_ = *f;
            } else {
                return make_error(Errc::usage, "", std::nullopt, "MetaImage takes the option compress, not '" + k + "'");
            }
        }
        return Status::success();
    }

    Status accepts(const Spec&) const override { return Status::success(); }

    std::vector<std::string> drops(const Spec& s) const override {
        unsigned keeps = keeps_spacing | keeps_position | keeps_orientation | keeps_frame_duration;
        if (s.frame != Frame::scanner) keeps |= keeps_frame;  // MetaImage states patient frames only (in LPS)
        bool only_ours = true;
        for (const auto& kv : s.metadata) only_ours &= kv.first.rfind("metaimage:", 0) == 0;
        if (only_ours) keeps |= keeps_metadata;
        return unkept(s, keeps);
    }

    Status write(const Volume& v, Sink& out) override {
        const std::string h = header(v.spec, "LOCAL", compress_ && out.seekable());
        VOLIO_TRY(out.write(h));
        if (!(compress_ && out.seekable())) return write_data(v, out, compress_);
        const std::uint64_t start = out.written();
        VOLIO_TRY(write_data(v, out, true));
        // The placeholder line "CompressedDataSize = <20 spaces>" gets the size.
        const auto at = h.find("CompressedDataSize = ");
        std::string n = std::to_string(out.written() - start);
        n.resize(kSizeWidth, ' ');
        return out.overwrite(at + 21, std::as_bytes(std::span<const char>(n.data(), n.size())));
    }

    bool writes_files(const Spec&, const std::string& path) const override { return is_mhd(path); }

    Status write_files(const Volume& v, const std::string& path, bool no_clobber) override {
        std::string stem = path.substr(0, path.size() - 4);
        const std::string data_path = stem + (compress_ ? ".zraw" : ".raw");
        auto data = AtomicFile::create(data_path, no_clobber);
        if (!data) return data.take_error();
        auto head = AtomicFile::create(path, no_clobber);
        if (!head) return head.take_error();
        CountingSink counted(**data);
        VOLIO_TRY(write_data(v, counted, compress_));
        std::string h = header(v.spec, base_name(data_path), compress_);
        if (compress_) {
            const auto at = h.find("CompressedDataSize = ");
            std::string n = std::to_string(counted.written());
            n.resize(kSizeWidth, ' ');
            h.replace(at + 21, kSizeWidth, n);
        }
        VOLIO_TRY((*head)->write(h));
        return commit_files({data->get(), head->get()});
    }

private:
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string.
    std::string header(const Spec& spec, const std::string& data_file, bool size_field) const {
        Spec s = spec;
        convert_frame(s, Frame::lps);
        const bool four = s.frames > 1;
        const unsigned n = four ? 4 : 3;
        std::string h;
        auto line = [&h](std::string_view key, std::initializer_list<std::string> values) {
            h.append(key);
            h.append(" =");
            for (const auto& v : values) {
                h += ' ';
                h.append(v);
            }
            h += '\n';
        };
        line("ObjectType", {"Image"});
        line("NDims", {std::to_string(n)});
        line("BinaryData", {"True"});
        line("BinaryDataByteOrderMSB", {endian::host_is_little ? "False" : "True"});
        line("CompressedData", {compress_ ? "True" : "False"});
        if (size_field) line("CompressedDataSize", {std::string(kSizeWidth, ' ')});
        h.append("TransformMatrix =");
        for (unsigned i = 0; i < n; ++i)
            for (unsigned j = 0; j < n; ++j) {
                h += ' ';
                h.append(num(i < 3 && j < 3 ? s.orientation[3 * i + j] : (i == j ? 1.0 : 0.0)));
            }
        h += '\n';
        std::array<double, 3> origin{};
        for (int j = 0; j < 3; ++j) {
            origin[j] = s.position[j];
            for (int i = 0; i < 3; ++i)
                origin[j] -= s.orientation[3 * i + j] * s.spacing[i] * (static_cast<double>(s.dims[i]) - 1) / 2;
        }
        if (four) {
            line("Offset", {num(origin[0]), num(origin[1]), num(origin[2]), "0"});
            line("CenterOfRotation", {"0", "0", "0", "0"});
        } else {
            line("Offset", {num(origin[0]), num(origin[1]), num(origin[2])});
            line("CenterOfRotation", {"0", "0", "0"});
        }
        if (is_patient(s.frame)) {
            line("AnatomicalOrientation", {four ? anatomical_code(s.orientation) + "?" : anatomical_code(s.orientation)});
        } else {
            for (const auto& [k, v] : s.metadata)
                if (k == "metaimage:AnatomicalOrientation") line("AnatomicalOrientation", {one_line(v)});
        }
        if (four) {
            line("ElementSpacing", {num(s.spacing[0]), num(s.spacing[1]), num(s.spacing[2]), num(s.frame_duration)});
            line("DimSize", {std::to_string(s.dims[0]), std::to_string(s.dims[1]), std::to_string(s.dims[2]),
                             std::to_string(s.frames)});
        } else {
            line("ElementSpacing", {num(s.spacing[0]), num(s.spacing[1]), num(s.spacing[2])});
            line("DimSize", {std::to_string(s.dims[0]), std::to_string(s.dims[1]), std::to_string(s.dims[2])});
        }
        if (s.channel_count() > 1) line("ElementNumberOfChannels", {std::to_string(s.channel_count())});
        line("ElementType", {element_type_name(s.type)});
        line("ElementDataFile", {data_file});
        return h;
    }

    static Status write_data(const Volume& v, Sink& out, bool compress) {
        std::unique_ptr<codecs::CompressStream> z;
        if (compress) z = codecs::make_compressor(codecs::Compression::zlib, out);
        for (const auto& f : v.frames) VOLIO_TRY(z ? z->write(f.bytes()) : out.write(f.bytes()));
        return z ? z->finish() : Status::success();
    }

    bool compress_ = false;
};

}  // namespace

std::unique_ptr<Writer> make_writer() { return std::make_unique<MetaImageWriter>(); }

}  // namespace volio::metaimage
