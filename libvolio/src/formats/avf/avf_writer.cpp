// AVF writer: the header Virvo writes, then every sample as text, built in a
// ~1 MiB buffer with std::to_chars and handed to the sink in big writes.
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "formats/avf/avf.h"

namespace volio::avf {

namespace {

constexpr std::size_t kFlushAt = std::size_t{1} << 20;
constexpr std::size_t kSlack = 256;  // more than any one value, line break or comment line

// Decimal text of 0..255, for 8-bit samples.
struct ByteDigits {
    std::array<std::array<char, 4>, 256> text{};
    std::array<unsigned char, 256> len{};
    constexpr ByteDigits() {
        for (unsigned v = 0; v < 256; ++v) {
            unsigned n = v < 10 ? 1 : v < 100 ? 2 : 3;
            unsigned x = v;
            for (unsigned i = n; i-- > 0; x /= 10) text[v][i] = static_cast<char>('0' + x % 10);
            len[v] = static_cast<unsigned char>(n);
        }
    }
};
constexpr ByteDigits kByteDigits{};

// Shortest text that reads back to the same float; nan, -nan, inf, -inf.
inline char* put_f32(char* p, float v) {
    if (std::isnan(v)) {
        const bool neg = std::signbit(v);
        std::memcpy(p, neg ? "-nan" : "nan", neg ? 4 : 3);
        return p + (neg ? 4 : 3);
    }
    return std::to_chars(p, p + 32, v).ptr;
}

std::string real_text(double d) {
    if (std::isnan(d)) return std::signbit(d) ? "-nan" : "nan";
    char b[40];
    return std::string(b, std::to_chars(b, b + sizeof b, d).ptr);
}

class Output {
public:
    explicit Output(Sink& sink) : sink_(sink), buf_(kFlushAt + kSlack), p_(buf_.data()) {}
    char*& p() { return p_; }
    // Hands the buffer to the sink once it holds kFlushAt bytes.
    Status maybe_flush() { return p_ - buf_.data() >= static_cast<std::ptrdiff_t>(kFlushAt) ? flush() : Status{}; }
    Status flush() {
        const std::size_t n = static_cast<std::size_t>(p_ - buf_.data());
        p_ = buf_.data();
        return n ? sink_.write(buf_.data(), n) : Status{};
    }
    Status put(std::string_view s) {
        std::memcpy(p_, s.data(), s.size());  // callers keep s under kSlack
        p_ += s.size();
        return maybe_flush();
    }

private:
    Sink& sink_;
    std::vector<char> buf_;
    char* p_;
};

class AvfWriter final : public Writer {
public:
    // AVF has one MIN/MAX for all channels and no names, TFs, icon or orientation.
    std::vector<std::string> drops(const Spec& s) const override {
        auto out = unkept(s, keeps_spacing | keeps_position | keeps_frame_duration | keeps_ranges);
        for (const auto& c : s.channels)
            if (c.range != s.channels[0].range || c.mapped != s.channels[0].mapped) {
                out.push_back("per-channel ranges (AVF keeps channel 0's for all)");
                break;
            }
        return out;
    }

    Status accepts(const Spec& s) const override {
        auto no = [](std::string msg) {
            return Status(make_error(Errc::unsupported, "", std::nullopt, std::move(msg)));
        };
        if (s.type != SampleType::u8 && s.type != SampleType::u16 && s.type != SampleType::f32) {
            const bool to_float = s.type == SampleType::f64;
            const char* target = to_float ? "float32"
                                 : s.type == SampleType::i8 ? "uint8"
                                                            : "uint16";
            return no(std::string("AVF holds uint8, uint16 and float32 samples, the volume is ") +
                      sample_type_name(s.type) + ": convert with --type " + target +
                      (to_float ? "" : " (and --range MIN MAX)"));
        }
        if (s.channels.empty()) return no("AVF needs at least one channel, the volume has none");
        const Range r = minmax(s);
        if (!(r.min <= r.max))
            return no("AVF stores one MIN <= MAX for the volume, channel 0 has " +
                      real_text(r.min) + ".." + real_text(r.max));
        return Status::success();
    }

    Status write(const Volume& v, Sink& sink) override {
        VOLIO_TRY(accepts(v.spec));
        const Spec& s = v.spec;
        const Range r = minmax(s);
        Output out(sink);
        auto line = [&](const char* key, const std::string& value) {
            return out.put(std::string(key) + " " + value + "\n");
        };
        VOLIO_TRY(line("WIDTH", std::to_string(s.dims[0])));
        VOLIO_TRY(line("HEIGHT", std::to_string(s.dims[1])));
        VOLIO_TRY(line("SLICES", std::to_string(s.dims[2])));
        VOLIO_TRY(line("FRAMES", std::to_string(s.frames)));
        VOLIO_TRY(line("MIN", real_text(r.min)));
        VOLIO_TRY(line("MAX", real_text(r.max)));
        VOLIO_TRY(line("XDIST", real_text(s.spacing[0])));
        VOLIO_TRY(line("YDIST", real_text(s.spacing[1])));
        VOLIO_TRY(line("ZDIST", real_text(s.spacing[2])));
        VOLIO_TRY(line("XPOS", real_text(s.position[0])));
        VOLIO_TRY(line("YPOS", real_text(s.position[1])));
        VOLIO_TRY(line("ZPOS", real_text(s.position[2])));
        VOLIO_TRY(line("TIME", real_text(s.frame_duration)));
        VOLIO_TRY(line("BPC", std::to_string(sample_size(s.type))));
        VOLIO_TRY(line("CHANNELS", std::to_string(s.channels.size())));

        const std::uint64_t row = s.dims[0] * s.channels.size();
        for (std::uint64_t f = 0; f < s.frames; ++f) {
            const std::byte* data = v.frames[f].data();
            std::uint64_t i = 0;
            for (std::uint64_t z = 0; z < s.dims[2]; ++z) {
                VOLIO_TRY(out.put(s.frames == 1 ? "# Slice " + std::to_string(z) + "\n"
                                                : "# Frame " + std::to_string(f) + ", slice " +
                                                      std::to_string(z) + "\n"));
                for (std::uint64_t y = 0; y < s.dims[1]; ++y) {
                    switch (s.type) {
                        case SampleType::u8: VOLIO_TRY(put_row<std::uint8_t>(out, data, i, row)); break;
                        case SampleType::u16: VOLIO_TRY(put_row<std::uint16_t>(out, data, i, row)); break;
                        default: VOLIO_TRY(put_row<float>(out, data, i, row)); break;
                    }
                    i += row;
                }
            }
        }
        return out.flush();
    }

private:
    // MIN/MAX of the file: the mapping of integer data, the value range of float data.
    static Range minmax(const Spec& s) {
        return is_float(s.type) ? s.channels[0].range : s.channels[0].mapped;
    }

    // Samples [first, first + n) of `data`, separated by spaces, then a line break.
    template <class T>
    static Status put_row(Output& out, const std::byte* data, std::uint64_t first, std::uint64_t n) {
        char*& p = out.p();
        const std::byte* src = data + first * sizeof(T);
        for (std::uint64_t j = 0; j < n; ++j) {
            T v;
            std::memcpy(&v, src + j * sizeof(T), sizeof(T));
            if constexpr (sizeof(T) == 1) {
                std::memcpy(p, kByteDigits.text[v].data(), 4);
                p += kByteDigits.len[v];
            } else if constexpr (sizeof(T) == 2) {
                p = std::to_chars(p, p + 8, static_cast<unsigned>(v)).ptr;
            } else {
                p = put_f32(p, v);
            }
            *p++ = j + 1 < n ? ' ' : '\n';
            VOLIO_TRY(out.maybe_flush());
        }
        return Status::success();
    }
};

}  // namespace

std::unique_ptr<Writer> make_writer() { return std::make_unique<AvfWriter>(); }

}  // namespace volio::avf
