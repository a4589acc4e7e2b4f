// Writing Nrrd: NRRD0005, axes [channels] x y z [time], space directions and
// origin from the model's geometry, the kept comments and key/value pairs.
// Attached (.nrrd) by default; detached (.nhdr, or the option detached=1) puts
// the data in a file next to the header, named relative to it: both written to
// temporaries, the data committed first, all or nothing (write_files).
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "codecs/endian.h"
#include "formats/nrrd/nrrd_data.h"
#include "io/atomic_file.h"
#include "io/commit_files.h"

namespace volio::nrrd {

namespace {

std::string num(double v) {
    char buf[40];
    auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest form that reads back exactly
    return std::string(buf, r.ptr);
}

std::string vec(const std::array<double, 3>& v) {
    std::string out = "(";  // appended piecewise: GCC 12 warns falsely (-Wrestrict) on "(" + std::string
    for (int i = 0; i < 3; ++i) {
        if (i) out += ',';
        out += num(v[i]);
    }
    out += ')';
    return out;
}

// Field values are one line: a newline would end the field (and forge the next).
std::string one_line(const std::string& s) {
    std::string out = s;
    for (char& c : out)
        if (c == '\n' || c == '\r') c = ' ';
    return out;
}

std::string escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '\n') out += "\\n";
        else if (c == '\\') out += "\\\\";
        else out += c;
    }
    return out;
}

const char* type_name(SampleType t) {
    switch (t) {
        case SampleType::u8: return "uint8";
        case SampleType::i8: return "int8";
        case SampleType::u16: return "uint16";
        case SampleType::i16: return "int16";
        case SampleType::u32: return "uint32";
        case SampleType::i32: return "int32";
        case SampleType::f32: return "float";
        case SampleType::f64: return "double";
    }
    return "uint8";
}

bool is_3d_space(const std::string& s) {
    static const char* names[] = {"right-anterior-superior", "RAS", "left-anterior-superior", "LAS",
                                  "left-posterior-superior", "LPS", "scanner-xyz", "3D-right-handed",
                                  "3D-left-handed"};
    std::string l = s;
    for (char& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    for (const char* n : names) {
        std::string m = n;
        for (char& c : m) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        if (l == m) return true;
    }
    return false;
}

std::string base_name(const std::string& p) {
    auto s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

std::string parent_dir(const std::string& p) {
    auto s = p.find_last_of('/');
    if (s == std::string::npos) return ".";
    return s == 0 ? "/" : p.substr(0, s);
}

class NrrdWriter final : public Writer {
public:
    Status configure(const FormatOptions& options) override {
        auto bad = [](std::string m) { return Status(make_error(Errc::usage, "", std::nullopt, std::move(m))); };
        for (const auto& [k, v] : options) {
            if (k == "detached") {
                if (v == "1" || v == "true" || v == "yes" || v.empty()) detached_ = true;
                else if (v == "0" || v == "false" || v == "no") detached_ = false;
                else return bad("Nrrd option detached takes 1 or 0, not '" + v + "'");
            } else if (k == "encoding") {
                if (v == "raw") encoding_ = Encoding::raw;
                else if (v == "gzip" || v == "gz") encoding_ = Encoding::gzip;
                else if (v == "bzip2" || v == "bz2") encoding_ = Encoding::bzip2;
                else if (v == "ascii" || v == "text") encoding_ = Encoding::ascii;
                else if (v == "hex") encoding_ = Encoding::hex;
                else return bad("Nrrd option encoding takes raw, gzip, bzip2, ascii or hex, not '" + v + "'");
            } else if (k == "endian") {
                if (v == "little") big_ = false;
                else if (v == "big") big_ = true;
                else return bad("Nrrd option endian takes little or big, not '" + v + "'");
            } else {
                return bad("Nrrd takes the options detached, encoding and endian, not '" + k + "'");
            }
        }
        return Status::success();
    }

    Status accepts(const Spec&) const override { return Status::success(); }

    std::vector<std::string> drops(const Spec& s) const override {
        unsigned keeps = keeps_spacing | keeps_position | keeps_orientation | keeps_frame | keeps_metadata;
        if (s.frames <= 1) keeps |= keeps_frame_duration;
        return unkept(s, keeps);
    }

    Status write(const Volume& v, Sink& out) override {
        if (detached(out.name()))
            return make_error(Errc::unsupported, out.name(), std::nullopt,
                              "a detached Nrrd is two files (header and data): write it to a path");
        VOLIO_TRY(out.write(header(v.spec, "")));
        return write_data(v, out);
    }

    bool writes_files(const Spec&, const std::string& path) const override { return detached(path); }

    Status accepts_stream(const Spec&, const std::string& name) const override {
        if (!detached(name)) return Status::success();
        return make_error(Errc::unsupported, name, std::nullopt,
                          "a detached Nrrd is two files (header and data), not one stream: write it to a "
                          "path, or write an attached .nrrd");
    }

    // The data file next to the header, then the header; a failure removes
    // both, and --no-clobber refuses if either exists. Through a symbolic link
    // the header's target is replaced, so the data goes beside the target.
    Status write_files(const Volume& v, const std::string& path, bool no_clobber) override {
        auto head = AtomicFile::create(path, no_clobber, /*one_of_set=*/true);
        if (!head) return head.take_error();
        std::string stem = base_name((*head)->target());
        if (auto dot = stem.find_last_of('.'); dot != std::string::npos && dot > 0) stem.resize(dot);
        const std::string data_name = stem + (encoding_ == Encoding::gzip    ? ".raw.gz"
                                              : encoding_ == Encoding::bzip2 ? ".raw.bz2"
                                              : encoding_ == Encoding::raw   ? ".raw"
                                                                             : ".txt");
        auto data = AtomicFile::create(parent_dir((*head)->target()) + "/" + data_name, no_clobber, true);
        if (!data) return data.take_error();
        VOLIO_TRY(write_data(v, **data));
        VOLIO_TRY((*head)->write(header(v.spec, data_name)));
        return commit_files({data->get(), head->get()});
    }

private:
    bool detached(const std::string& name) const {
        std::string lname = name;
        for (char& c : lname) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return detached_ || (lname.size() > 5 && lname.compare(lname.size() - 5, 5, ".nhdr") == 0);
    }

    std::string header(const Spec& s, const std::string& data_name) const {
        const bool channels = s.channel_count() > 1, frames = s.frames > 1;
        const std::size_t ss = sample_size(s.type);
        auto meta = [&](const std::string& k) -> const std::string* {
            for (const auto& [mk, mv] : s.metadata)
                if (mk == k) return &mv;
            return nullptr;
        };
        std::string h = "NRRD0005\n";
        h += "# Complete NRRD file format specification at:\n# http://teem.sourceforge.net/nrrd/format.html\n";
        if (const auto* c = meta("nrrd:content")) h += "content: " + one_line(*c) + "\n";
        h += std::string("type: ") + type_name(s.type) + "\n";
        h += "dimension: " + std::to_string(3 + channels + frames) + "\n";
        // The frame's space; without one a 3-D space kept as metadata, else none named.
        const std::string* space = meta("nrrd:space");
        if (const char* named = space_of_frame(s.frame)) h += std::string("space: ") + named + "\n";
        else if (space && is_3d_space(*space)) h += "space: " + one_line(*space) + "\n";
        else h += "space dimension: 3\n";
        h += "sizes:";
        auto add_size = [&h](std::uint64_t n) {
            h += ' ';
            h += std::to_string(n);
        };
        if (channels) add_size(s.channel_count());
        for (auto d : s.dims) add_size(d);
        if (frames) add_size(s.frames);
        h += "\nspace directions:";
        if (channels) h += " none";
        std::array<std::array<double, 3>, 3> dir{};
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) dir[i][j] = s.orientation[3 * i + j] * s.spacing[i];
            h += ' ';
            h += vec(dir[i]);
        }
        if (frames) h += " none";
        h += "\nkinds:";
        if (channels) {
            const std::string* k = meta("nrrd:channel kind");
            std::string kind = k && !k->empty() && *k != "domain" && *k != "space" && *k != "time" ? *k
                               : s.channel_count() == 3                                          ? "RGB-color"
                               : s.channel_count() == 4                                          ? "RGBA-color"
                                                                                                 : "vector";
            h += " " + kind;
        }
        h += " domain domain domain";
        if (frames) h += " time";
        h += "\n";
        if (ss > 1 && encoding_ != Encoding::ascii) h += std::string("endian: ") + (big_ ? "big" : "little") + "\n";
        h += std::string("encoding: ") + encoding_name(encoding_) + "\n";
        std::array<double, 3> origin{};
        for (int j = 0; j < 3; ++j) {
            origin[j] = s.position[j];
            for (int i = 0; i < 3; ++i) origin[j] -= dir[i][j] * (static_cast<double>(s.dims[i]) - 1) / 2;
        }
        h += "space origin: ";
        h += vec(origin);
        h += '\n';
        if (const auto* m = meta("nrrd:measurement frame")) h += "measurement frame: " + one_line(*m) + "\n";
        for (const auto& [k, val] : s.metadata) {
            if (k == "nrrd:comment") {
                if (val == "Complete NRRD file format specification at:" ||
                    val == "http://teem.sourceforge.net/nrrd/format.html")
                    continue;  // written above already
                h += "# ";
                h += escape(val);
                h += '\n';
            } else if (k.rfind("nrrd:", 0) != 0 && k.find(":=") == std::string::npos && !k.empty()) {
                h += escape(k);
                h += ":=";
                h += escape(val);
                h += '\n';
            }
        }
        if (!data_name.empty()) h += "data file: " + data_name + "\n";
        else h += "\n";
        return h;
    }

    Status write_data(const Volume& v, Sink& out) const {
        const std::size_t ss = sample_size(v.spec.type);
        const bool swap = ss > 1 && encoding_ != Encoding::ascii && big_ == endian::host_is_little;
        auto enc = make_encoder(encoding_, out, v.spec.type, v.spec.dims[0] * v.spec.channel_count());
        std::vector<std::byte> chunk;
        for (const auto& f : v.frames) {
            if (!swap) {
                VOLIO_TRY(enc->write(f.bytes()));
                continue;
            }
            const std::size_t step = (std::size_t{1} << 20) / ss * ss;
            for (std::size_t at = 0; at < f.size(); at += step) {
                const std::size_t n = std::min(step, f.size() - at);
                chunk.assign(f.data() + at, f.data() + at + n);
                endian::swap_samples(chunk, ss);
                VOLIO_TRY(enc->write(chunk));
            }
        }
        return enc->finish();
    }

    bool detached_ = false;
    Encoding encoding_ = Encoding::raw;
    bool big_ = !endian::host_is_little;
};

}  // namespace

std::unique_ptr<Writer> make_writer() { return std::make_unique<NrrdWriter>(); }

}  // namespace volio::nrrd
