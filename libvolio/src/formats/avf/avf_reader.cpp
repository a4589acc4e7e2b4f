// AVF reader: a hand-written tokenizer over the source, read in chunks (or in
// place when the source is already in memory), and std::from_chars.
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "formats/avf/avf.h"

namespace volio::avf {

namespace {

constexpr std::size_t kDataChunk = std::size_t{4} << 20;
constexpr std::size_t kHeaderChunk = std::size_t{64} << 10;

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) {
    std::uint64_t r = 0;
    return checked_add(a, b, r) ? r : std::numeric_limits<std::uint64_t>::max();
}

// A token as quoted in messages: at most 40 bytes, other than printable ASCII as \xNN.
std::string show(std::string_view tok) {
    std::string s = "'";
    static const char* hex = "0123456789abcdef";
    for (std::size_t i = 0; i < tok.size() && i < 40; ++i) {
        unsigned char c = static_cast<unsigned char>(tok[i]);
        if (c >= 0x20 && c < 0x7f && c != '\'') {
            s += static_cast<char>(c);
        } else {
            s += "\\x";
            s += hex[c >> 4];
            s += hex[c & 15];
        }
    }
    if (tok.size() > 40) s += "...";
    return s + "'";
}

std::string number_text(double d) {
    char b[40];
    auto r = std::to_chars(b, b + sizeof b, d);
    return std::string(b, r.ptr);
}

std::string upper(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return out;
}

// ---------------------------------------------------------------------------
// Numbers.

enum class Parsed { ok, not_number, too_large };

// For a decimal number that from_chars found out of range: is its magnitude
// below 1 (an underflow) rather than huge (an overflow)?
bool magnitude_below_one(const char* t, const char* q) {
    if (t < q && (*t == '+' || *t == '-')) ++t;
    long lead = 0;  // decimal exponent of the first significant digit
    bool found = false;
    long int_digits = 0, zeros_after_point = 0;
    bool point = false;
    for (; t < q && *t != 'e' && *t != 'E'; ++t) {
        if (*t == '.') { point = true; continue; }
        if (!found) {
            if (*t == '0') {
                if (point) ++zeros_after_point;
                continue;
            }
            found = true;
            lead = point ? -zeros_after_point - 1 : 0;
        }
        if (!point) ++int_digits;
    }
    if (!found) return true;  // all zeros
    if (lead == 0) lead = int_digits - 1;
    long exp = 0;
    if (t < q) {  // at 'e'
        ++t;
        bool neg = false;
        if (t < q && (*t == '+' || *t == '-')) neg = *t++ == '-';
        for (; t < q; ++t) exp = std::min<long>(exp * 10 + (*t - '0'), 1L << 30);
        if (neg) exp = -exp;
    }
    return lead + exp < 0;
}

// A real number: what std::from_chars accepts (general format, nan, inf,
// infinity, any case) plus an optional leading '+'. The whole token must be
// the number. Values below the smallest double become +-0; values beyond the
// largest are too_large.
Parsed parse_real(const char* t, const char* q, double& v) {
    if (t < q && *t == '+') {
        ++t;
        if (t < q && (*t == '+' || *t == '-')) return Parsed::not_number;
    }
    auto r = std::from_chars(t, q, v);
    if (r.ptr != q || t == q) return Parsed::not_number;
    if (r.ec == std::errc{}) return Parsed::ok;
    if (r.ec != std::errc::result_out_of_range) return Parsed::not_number;
    if (!magnitude_below_one(t, q)) return Parsed::too_large;
    v = *t == '-' ? -0.0 : 0.0;
    return Parsed::ok;
}

// A float32 sample: parsed as float directly (no double rounding).
Parsed parse_f32(const char* t, const char* q, float& v) {
    const char* s = t;
    if (s < q && *s == '+') {
        ++s;
        if (s < q && (*s == '+' || *s == '-')) return Parsed::not_number;
    }
    auto r = std::from_chars(s, q, v);
    if (r.ptr != q || s == q) return Parsed::not_number;
    if (r.ec == std::errc{}) return Parsed::ok;
    if (r.ec != std::errc::result_out_of_range) return Parsed::not_number;
    // Out of float's range: an underflow rounds to a subnormal or zero, an overflow is refused.
    double d = 0;
    Parsed p = parse_real(t, q, d);
    if (p != Parsed::ok) return p;
    if (std::fabs(d) > static_cast<double>(std::numeric_limits<float>::max())) return Parsed::too_large;
    v = static_cast<float>(d);
    return Parsed::ok;
}

// Any other spelling of an integer sample ("+7", "7.0", "7e1", "-0").
bool slow_uint(const char* t, const char* q, unsigned max, unsigned& v) {
    double d = 0;
    if (parse_real(t, q, d) != Parsed::ok) return false;
    if (!(d >= 0.0 && d <= static_cast<double>(max)) || std::floor(d) != d) return false;
    v = static_cast<unsigned>(d);
    return true;
}

// A header count (WIDTH, FRAMES, BPC ...): a whole number >= 0.
std::optional<std::uint64_t> parse_count(std::string_view tok) {
    const char* t = tok.data();
    const char* q = t + tok.size();
    if (t < q && *t == '+') ++t;
    std::uint64_t v = 0;
    auto r = std::from_chars(t, q, v);
    if (r.ptr == q && t < q) {
        if (r.ec == std::errc{}) return v;
        return std::nullopt;  // beyond 64 bits
    }
    double d = 0;
    if (parse_real(tok.data(), q, d) != Parsed::ok) return std::nullopt;
    if (!(d >= 0.0 && d <= 9007199254740992.0) || std::floor(d) != d) return std::nullopt;
    return static_cast<std::uint64_t>(d);
}

// ---------------------------------------------------------------------------
// The tokenizer's window on the text.

struct Scanner {
    const Source* src = nullptr;
    const char* buf = nullptr;  // window start; absolute offset `base`
    const char* p = nullptr;    // cursor
    const char* e = nullptr;    // end of the bytes in the window
    std::uint64_t base = 0;
    std::uint64_t end = 0;      // absolute end of the text the scanner may look at
    std::size_t chunk = 0;
    bool in_memory = false;
    std::vector<char> store;
    std::optional<Error> failure;

    // The text [start, stop) of `s`.
    void reset(const Source& s, std::uint64_t start, std::uint64_t stop, std::size_t chunk_bytes) {
        src = &s;
        end = stop;
        chunk = chunk_bytes;
        failure.reset();
        auto mem = s.memory();
        in_memory = !mem.empty() && mem.size() == s.size();
        if (in_memory) {
            buf = reinterpret_cast<const char*>(mem.data());
            base = 0;
            e = buf + stop;
            p = buf + start;
        } else {
            if (store.size() < chunk + kMaxToken + 1) store.resize(chunk + kMaxToken + 1);
            buf = p = e = store.data();
            base = start;
        }
    }

    std::uint64_t offset(const char* q) const { return base + static_cast<std::uint64_t>(q - buf); }
    std::uint64_t offset() const { return offset(p); }

    void seek(std::uint64_t off) {
        failure.reset();
        if (in_memory || (off >= base && off <= offset(e))) {
            p = buf + (off - base);
        } else {
            buf = p = e = store.data();
            base = off;
        }
    }

    // Moves the bytes [keep, e) to the front of the window and reads more
    // after them (a short read is fine: only 0 bytes means the end). `keep`
    // is updated to where those bytes are now (also when nothing more came).
    // False at the end of the text or on a read error.
    bool refill(const char*& keep) {
        if (in_memory || failure) return false;
        const std::uint64_t next = offset(e);
        if (next >= end) return false;
        const std::size_t kept = static_cast<std::size_t>(e - keep);
        const std::uint64_t keep_off = offset(keep);
        if (kept && keep != store.data()) std::memmove(store.data(), keep, kept);
        buf = keep = store.data();
        base = keep_off;
        e = buf + kept;
        const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, end - next));
        auto n = src->read_some(next, {reinterpret_cast<std::byte*>(store.data()) + kept, want});
        if (!n) {
            failure = n.take_error();
            return false;
        }
        e += *n;
        if (*n == 0) end = next;  // the source is shorter than it said
        return *n > 0;
    }

    // Skips separators and comments. True when p is at a token, false at the
    // end of the text (or on a read error: `failure`).
    bool skip_separators() {
        bool comment = false;
        for (;;) {
            if (comment && p < e) {
                const void* nl = std::memchr(p, '\n', static_cast<std::size_t>(e - p));
                if (nl) {
                    p = static_cast<const char*>(nl) + 1;
                    comment = false;
                } else {
                    p = e;
                }
            }
            if (!comment) {
                while (p < e) {
                    unsigned char c = kClass[*p];
                    if (c == kToken) return true;
                    ++p;
                    if (c == kComment) {
                        comment = true;
                        break;
                    }
                }
                if (comment) continue;
            }
            const char* keep = e;
            bool more = refill(keep);
            p = keep;
            if (!more) return false;
        }
    }

    // At a token: sets t to its first byte and p past its last. False when it
    // is longer than kMaxToken or on a read error (`failure`).
    bool token(const char*& t) {
        t = p;
        for (;;) {
            while (p < e && kClass[*p] == kToken) ++p;
            if (p < e || in_memory) break;
            const std::size_t len = static_cast<std::size_t>(p - t);
            if (len > kMaxToken) break;
            const char* keep = t;
            bool more = refill(keep);
            t = keep;
            p = keep + len;
            if (!more) {
                if (failure) return false;
                break;
            }
        }
        if (static_cast<std::size_t>(p - t) > kMaxToken) {
            failure = src->error(Errc::corrupt, offset(t),
                                 "token longer than " + std::to_string(kMaxToken) + " bytes (" +
                                     show(std::string_view(t, kMaxToken)) + ")");
            return false;
        }
        return true;
    }
};

// ---------------------------------------------------------------------------

enum class Kind { u8, u16, f32, scalar8 };

struct Header {
    std::optional<std::uint64_t> width, height, slices;
    std::uint64_t frames = 1, bpc = 1, channels = 1;
    bool bpc_given = false, channels_given = false, scalar8 = false;
    std::uint64_t bpc_off = 0, channels_off = 0;
    double min = 0.0, max = 1.0;
    std::uint64_t range_off = 0;  // where the later of MIN and MAX is
    std::array<double, 3> dist{1.0, 1.0, 1.0};
    std::array<double, 3> pos{0.0, 0.0, 0.0};
    double time = 1.0;
};

class AvfReader final : public Reader {
public:
    Result<Spec> open(const Source& src, const Limits& limits) override {
        src_ = &src;
        frame_start_.clear();
        data_ready_ = trailing_checked_ = false;

        Header h;
        std::uint64_t data_start = 0;
        VOLIO_TRY(parse_header(src, limits, h, data_start));

        auto corrupt = [&](std::uint64_t off, std::string msg) {
            return src.error(Errc::corrupt, off, std::move(msg));
        };
        for (auto [v, name] : {std::pair{&h.width, "WIDTH"}, std::pair{&h.height, "HEIGHT"},
                               std::pair{&h.slices, "SLICES"}})
            if (!v->has_value())
                return corrupt(data_start, std::string("header has no ") + name +
                                               " (WIDTH, HEIGHT and SLICES are required)");
        if (h.scalar8 && h.bpc_given && h.bpc != 1)
            return corrupt(h.bpc_off, "FORMAT SCALAR8 holds 8-bit values, the header also says BPC " +
                                          std::to_string(h.bpc));
        if (h.scalar8 && h.channels_given && h.channels != 1)
            return corrupt(h.channels_off,
                           "FORMAT SCALAR8 holds one channel, the header also says CHANNELS " +
                               std::to_string(h.channels));
        if (!(h.min <= h.max))
            return corrupt(h.range_off, "MIN " + number_text(h.min) + " is greater than MAX " +
                                            number_text(h.max));

        Spec s;
        s.dims = {*h.width, *h.height, *h.slices};
        s.frames = h.frames;
        s.type = h.bpc == 1 ? SampleType::u8 : h.bpc == 2 ? SampleType::u16 : SampleType::f32;
        s.set_channels(static_cast<std::uint32_t>(h.channels));  // <= max_channels, checked
        s.reset_ranges();
        for (auto& c : s.channels) {
            if (is_float(s.type))
                c.range = Range{h.min, h.max};
            else
                c.mapped = Range{h.min, h.max};
        }
        s.spacing = h.dist;
        s.position = h.pos;
        s.frame_duration = h.time;
        s.compression = "text";
        kind_ = h.scalar8 ? Kind::scalar8 : h.bpc == 1 ? Kind::u8 : h.bpc == 2 ? Kind::u16 : Kind::f32;

        // Every value takes at least one byte and a separator (but the last):
        // n values need 2n - 1 bytes. Refuse what the text cannot hold before
        // the gate sees (and anyone allocates) the declared size.
        const std::uint64_t remaining = src.size() - data_start;
        std::uint64_t per_frame = 0, values = 0;
        bool fits = checked_mul(s.dims[0], s.dims[1], per_frame) &&
                    checked_mul(per_frame, s.dims[2], per_frame) &&
                    checked_mul(per_frame, h.channels, per_frame) &&
                    checked_mul(per_frame, s.frames, values);
        const std::uint64_t can_hold = remaining / 2 + remaining % 2;  // (remaining + 1) / 2
        if (!fits || values > can_hold)
            return corrupt(data_start,
                           "header declares " +
                               (fits ? std::to_string(values)
                                     : std::string("more than 18446744073709551615")) +
                               " values but only " + std::to_string(remaining) +
                               " bytes of text follow");
        VOLIO_TRY(check_spec(s, limits, Evidence{remaining, true, data_start}, src.name()));

        per_frame_ = per_frame;
        values_ = values;
        frame_start_.push_back(data_start);
        spec_ = s;
        return s;
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        return read_slices(frame, 0, spec_.dims[2], out);
    }

    // Slices [z0, z1) of a frame: the values before z0 are skimmed (counted,
    // not decoded), those after z1 are not looked at.
    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                       std::span<std::byte> out) override {
        if (!src_ || frame_start_.empty() || frame >= spec_.frames || z0 > z1 ||
            z1 > spec_.dims[2] || out.size() != (z1 - z0) * spec_.bytes_per_slice())
            return make_error(Errc::internal, src_ ? src_->name() : "", std::nullopt,
                              "AVF: bad frame, slice range or buffer size");
        if (!data_ready_) {
            data_.reset(*src_, frame_start_[0], src_->size(), kDataChunk);
            data_ready_ = true;
        }
        // Frame f starts where frame f - 1 ends: find the frames before it.
        while (frame_start_.size() <= frame) {
            const std::uint64_t k = frame_start_.size() - 1;
            data_.seek(frame_start_[k]);
            VOLIO_TRY(skip_values(k, 0, per_frame_));
            frame_start_.push_back(data_.offset());
        }
        const std::uint64_t per_slice = per_frame_ / spec_.dims[2];
        data_.seek(frame_start_[frame]);
        VOLIO_TRY(skip_values(frame, 0, z0 * per_slice));
        const std::uint64_t first = z0 * per_slice, count = (z1 - z0) * per_slice;
        std::byte* o = out.data();
        switch (kind_) {
            case Kind::u8: VOLIO_TRY(parse_values<Kind::u8>(o, frame, first, count)); break;
            case Kind::u16: VOLIO_TRY(parse_values<Kind::u16>(o, frame, first, count)); break;
            case Kind::f32: VOLIO_TRY(parse_values<Kind::f32>(o, frame, first, count)); break;
            case Kind::scalar8: VOLIO_TRY(parse_values<Kind::scalar8>(o, frame, first, count)); break;
        }
        if (z1 < spec_.dims[2]) return Status::success();
        if (frame + 1 == frame_start_.size()) frame_start_.push_back(data_.offset());
        if (frame + 1 == spec_.frames && !trailing_checked_) {
            trailing_checked_ = true;
            if (data_.skip_separators())
                note("trailing-data", data_.offset(),
                     "text after the last of the " + std::to_string(values_) +
                         " values is ignored");
            data_.failure.reset();
        }
        return Status::success();
    }

private:
    Status parse_header(const Source& src, const Limits& limits, Header& h,
                        std::uint64_t& data_start) {
        const std::uint64_t max_header = limits.max_header_bytes;
        // Look no further than the limit plus one whole token.
        const std::uint64_t stop = std::min(src.size(), saturating_add(max_header, kMaxToken + 1));
        Scanner sc;
        sc.reset(src, 0, stop, kHeaderChunk);
        auto too_long = [&] {
            return Status(src.error(Errc::limit_exceeded, max_header,
                                    "header is longer than " + std::to_string(max_header) +
                                        " bytes, the limit for text headers"));
        };
        auto fail = [&](std::uint64_t off, std::string msg) {
            return Status(src.error(Errc::corrupt, off, std::move(msg)));
        };
        // Next token into `tok` at `off`; false at the end of the text.
        std::string_view tok;
        std::uint64_t off = 0;
        auto next = [&](bool& got) -> Status {
            got = false;
            if (!sc.skip_separators()) {
                if (sc.failure) return std::move(*sc.failure);
                if (stop < src.size()) return too_long();  // stopped at `stop`, not at the end
                off = sc.offset();
                return Status::success();
            }
            off = sc.offset();
            if (off > max_header) return too_long();
            const char* t = nullptr;
            if (!sc.token(t)) return std::move(*sc.failure);
            tok = std::string_view(t, static_cast<std::size_t>(sc.p - t));
            got = true;
            return Status::success();
        };

        for (;;) {
            bool got = false;
            VOLIO_TRY(next(got));
            if (!got) {  // the text ends inside the header: no data
                data_start = off;
                return Status::success();
            }
            double probe = 0;
            const unsigned char c0 = static_cast<unsigned char>(tok[0]);
            if (std::isdigit(c0) || c0 == '+' || c0 == '-' || c0 == '.' ||
                parse_real(tok.data(), tok.data() + tok.size(), probe) == Parsed::ok) {
                data_start = off;  // the first value
                return Status::success();
            }
            if (sc.offset() > max_header) return too_long();
            const std::uint64_t key_off = off;
            const std::string key = upper(tok.substr(0, 16));
            const bool known = tok.size() <= 16 &&
                               std::find(kKeywords.begin(), kKeywords.end(), key) != kKeywords.end();
            if (tok.size() <= 16 && key == "DATA") {
                data_start = sc.offset();
                return Status::success();
            }
            if (!known) return fail(key_off, "unknown keyword " + show(tok) + " in the header");
            VOLIO_TRY(next(got));
            if (!got) return fail(off, "file ends after " + key + " (a value must follow)");
            if (sc.offset() > max_header) return too_long();
            VOLIO_TRY(apply(src, limits, h, key, tok, off));
        }
    }

    static Status apply(const Source& src, const Limits& limits, Header& h, const std::string& key,
                        std::string_view val, std::uint64_t off) {
        auto fail = [&](Errc code, std::string msg) {
            return Status(src.error(code, off, std::move(msg)));
        };
        if (key == "FORMAT") {
            if (upper(val) != "SCALAR8")
                return fail(Errc::corrupt, "FORMAT " + show(val) +
                                               " is not supported (SCALAR8 is the only one)");
            h.scalar8 = true;
            return Status::success();
        }
        if (key == "WIDTH" || key == "HEIGHT" || key == "SLICES" || key == "FRAMES" ||
            key == "BPC" || key == "CHANNELS") {
            auto n = parse_count(val);
            if (!n) return fail(Errc::corrupt, key + " needs a whole number, found " + show(val));
            if (key == "WIDTH") h.width = *n;
            else if (key == "HEIGHT") h.height = *n;
            else if (key == "SLICES") h.slices = *n;
            else if (key == "FRAMES") h.frames = *n;
            else if (key == "BPC") {
                if (*n != 1 && *n != 2 && *n != 4)
                    return fail(Errc::corrupt, "BPC must be 1, 2 or 4, found " + show(val));
                h.bpc = *n;
                h.bpc_given = true;
                h.bpc_off = off;
            } else {
                if (*n > limits.max_channels)
                    return fail(Errc::limit_exceeded,
                                "header declares " + std::to_string(*n) +
                                    " channels, over the limit of " +
                                    std::to_string(limits.max_channels));
                h.channels = *n;
                h.channels_given = true;
                h.channels_off = off;
            }
            return Status::success();
        }
        double d = 0;
        if (parse_real(val.data(), val.data() + val.size(), d) != Parsed::ok)
            return fail(Errc::corrupt, key + " needs a number, found " + show(val));
        if (key == "MIN" || key == "MAX") {
            (key == "MIN" ? h.min : h.max) = d;
            h.range_off = off;
        } else if (key == "XDIST") h.dist[0] = d;
        else if (key == "YDIST") h.dist[1] = d;
        else if (key == "ZDIST") h.dist[2] = d;
        else if (key == "XPOS") h.pos[0] = d;
        else if (key == "YPOS") h.pos[1] = d;
        else if (key == "ZPOS") h.pos[2] = d;
        else h.time = d;  // TIME
        return Status::success();
    }

    [[gnu::cold]] Error end_error(std::uint64_t done) {
        if (data_.failure) return std::move(*data_.failure);
        return src_->error(Errc::corrupt, data_.offset(),
                           "file ends after " + std::to_string(done) + " of " +
                               std::to_string(values_) + " values");
    }

    [[gnu::cold]] Error value_error(const char* t, const char* q, std::uint64_t frame,
                                    std::uint64_t index) {
        const std::string_view tok(t, static_cast<std::size_t>(q - t));
        const std::uint64_t off = data_.offset(t);
        double d = 0;
        const Parsed p = parse_real(t, q, d);
        if (p == Parsed::not_number)
            return src_->error(Errc::corrupt, off,
                               show(tok) + " is not a number (frame " + std::to_string(frame) +
                                   ", value index " + std::to_string(index) + ")");
        switch (kind_) {
            case Kind::u8:
                return src_->error(Errc::corrupt, off,
                                   "value " + show(tok) + " is not an integer in 0..255 (BPC 1)");
            case Kind::u16:
                return src_->error(Errc::corrupt, off,
                                   "value " + show(tok) + " is not an integer in 0..65535 (BPC 2)");
            case Kind::f32:
                return src_->error(Errc::corrupt, off,
                                   "value " + show(tok) + " is beyond the float32 range");
            case Kind::scalar8: break;
        }
        return src_->error(Errc::corrupt, off,
                           "value " + show(tok) + " is not a number in 0..1 (FORMAT SCALAR8)");
    }

    // Counts `count` values of frame k, starting at value `first`, without decoding them.
    Status skip_values(std::uint64_t k, std::uint64_t first, std::uint64_t count) {
        for (std::uint64_t i = first; i < first + count; ++i) {
            if (!data_.skip_separators()) return end_error(k * per_frame_ + i);
            const char* t = nullptr;
            if (!data_.token(t)) return std::move(*data_.failure);
        }
        return Status::success();
    }

    // Decodes values [first, first + count) of `frame` into out (the
    // scanner is at value `first`). The loop
    // works on local copies of the window pointers (stores through `out`
    // may alias anything) and has a fast path for the common spelling of a
    // value: one separator, then plain digits (integers) or what
    // std::from_chars reads (floats), ending at a separator. Everything else
    // goes through the general tokenizer.
    template <Kind K>
    Status parse_values(std::byte* out, std::uint64_t frame, std::uint64_t first,
                        std::uint64_t count) {
        Scanner& sc = data_;
        const std::uint64_t n = first + count;
        const char* p = sc.p;
        const char* e = sc.e;
        for (std::uint64_t i = first; i < n; ++i) {
            if (p < e && kClass[*p] == kSeparator) ++p;
            if (!(p < e && kClass[*p] == kToken)) {
                sc.p = p;
                if (!sc.skip_separators()) return end_error(frame * per_frame_ + i);
                p = sc.p;
                e = sc.e;
            }
            const std::uint64_t j = i - first;  // index into out
            const char* const t = p;
            // No more text can follow e: a value may end there.
            const bool whole = sc.in_memory;
            if constexpr (K == Kind::u8 || K == Kind::u16) {
                constexpr unsigned kMax = K == Kind::u8 ? 255 : 65535;
                constexpr std::ptrdiff_t kLen = K == Kind::u8 ? 3 : 5;
                const char* lim = e - p > kLen ? p + kLen + 1 : e;
                unsigned v = 0;
                while (p < lim) {
                    const unsigned d = static_cast<unsigned>(static_cast<unsigned char>(*p)) - unsigned{'0'};
                    if (d > 9) break;
                    v = v * 10 + d;
                    ++p;
                }
                const bool ended = p < e ? kClass[*p] != kToken : whole;
                if (ended && p != t && p - t <= kLen && v <= kMax) {
                    if constexpr (K == Kind::u8) {
                        out[j] = static_cast<std::byte>(v);
                    } else {
                        const auto s16 = static_cast<std::uint16_t>(v);
                        std::memcpy(out + 2 * j, &s16, 2);
                    }
                    continue;
                }
            } else if constexpr (K == Kind::f32) {
                float v = 0;
                auto r = std::from_chars(p, e, v);
                if (r.ec == std::errc{} && (r.ptr < e ? kClass[*r.ptr] != kToken : whole)) {
                    p = r.ptr;
                    std::memcpy(out + 4 * j, &v, 4);
                    continue;
                }
            }
            // The general path: the whole token, then the careful parse.
            sc.p = t;
            const char* tok = nullptr;
            if (!sc.token(tok)) return std::move(*sc.failure);
            p = sc.p;
            e = sc.e;
            if constexpr (K == Kind::u8 || K == Kind::u16) {
                constexpr unsigned kMax = K == Kind::u8 ? 255 : 65535;
                unsigned v = 0;
                if (!slow_uint(tok, p, kMax, v)) return value_error(tok, p, frame, i);
                if constexpr (K == Kind::u8) {
                    out[j] = static_cast<std::byte>(v);
                } else {
                    const auto s16 = static_cast<std::uint16_t>(v);
                    std::memcpy(out + 2 * j, &s16, 2);
                }
            } else if constexpr (K == Kind::f32) {
                float v = 0;
                if (parse_f32(tok, p, v) != Parsed::ok) return value_error(tok, p, frame, i);
                std::memcpy(out + 4 * j, &v, 4);
            } else {
                double d = 0;
                if (parse_real(tok, p, d) != Parsed::ok || std::isnan(d))
                    return value_error(tok, p, frame, i);
                out[j] = static_cast<std::byte>(
                    static_cast<unsigned>(std::clamp(d, 0.0, 1.0) * 255.99));
            }
        }
        sc.p = p;
        return Status::success();
    }

    const Source* src_ = nullptr;
    Kind kind_ = Kind::u8;
    std::uint64_t per_frame_ = 0;  // values per frame
    std::uint64_t values_ = 0;     // values in the file
    std::vector<std::uint64_t> frame_start_;  // byte offsets of the frames found so far
    Scanner data_;
    bool data_ready_ = false;
    bool trailing_checked_ = false;
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<AvfReader>(); }

}  // namespace volio::avf
