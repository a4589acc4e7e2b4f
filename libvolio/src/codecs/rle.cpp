#include "codecs/rle.h"

#include <algorithm>
#include <condition_variable>
#include <bit>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <system_error>
#include <thread>

namespace volio::rle {

namespace {

constexpr std::size_t kMaxLiteral = 128;
constexpr std::size_t kMaxRepeat = 129;

// S = symbol size known at compile time (0 = use `sz` at run time), so the
// common 1-, 2- and 4-byte cases compare and copy without a memcmp call.
template <std::size_t S>
struct Sym {
    std::size_t sz;
    std::size_t size() const { return S ? S : sz; }
    bool equal(const std::byte* a, const std::byte* b) const {
        if constexpr (S == 1) return *a == *b;
        else return std::memcmp(a, b, size()) == 0;
    }
};

// Output cursor with a hard end: every token is checked to fit before it is written.
struct Out {
    std::byte* p;
    std::size_t n = 0, cap;
    bool room(std::size_t k) const { return k <= cap - n; }
    void put(std::byte b) { p[n++] = b; }
    void put(const std::byte* src, std::size_t k) {
        std::memcpy(p + n, src, k);
        n += k;
    }
};

std::uint64_t load64(const std::byte* p);

template <std::size_t S>
std::optional<std::size_t> encode_impl(std::span<const std::byte> in, Sym<S> sym, std::span<std::byte> dst) {
    const std::size_t s = sym.size();
    const std::size_t n = in.size() / s;
    const std::byte* p = in.data();
    Out out{dst.data(), 0, dst.size()};
    std::size_t i = 0;
    while (i < n) {
        std::size_t run = 1;
        while (i + run < n && run < kMaxRepeat && sym.equal(p + (i + run) * s, p + i * s)) ++run;
        if (run >= 2) {
            if (!out.room(1 + s)) return std::nullopt;
            out.put(std::byte(126 + run));
            out.put(p + i * s, s);
            i += run;
            continue;
        }
        // Literal run: up to the next pair of equal symbols.
        std::size_t len = 1;
        if constexpr (S == 2 && std::endian::native == std::endian::little) {
            // 16-bit symbols (CT, MR), four pairs a word: the same split as the loop below.
            const std::size_t stop = std::min(n, i + kMaxLiteral);
            std::size_t k = i + 1;
            while (k < stop && k + 5 <= n) {
                const std::uint64_t x = load64(p + k * 2) ^ load64(p + (k + 1) * 2);
                constexpr std::uint64_t lo = 0x0001000100010001ull, hi = 0x8000800080008000ull;
                const std::uint64_t m = (x - lo) & ~x & hi;  // lowest flagged lane is exact
                if (m) {
                    k += static_cast<std::size_t>(__builtin_ctzll(m)) / 16;
                    break;
                }
                k += 4;
            }
            len = std::min(k, stop) - i;
        }
        while (i + len < n && len < kMaxLiteral &&
               !(i + len + 1 < n && sym.equal(p + (i + len) * s, p + (i + len + 1) * s)))
            ++len;
        if (!out.room(1 + len * s)) return std::nullopt;
        out.put(std::byte(len - 1));
        out.put(p + i * s, len * s);
        i += len;
    }
    return out.n;
}

// Symbol size 1 (8-bit volumes, the common case), eight bytes at a time.
// Produces exactly the bytes of encode_impl<1>: the same runs, the same splits.
std::uint64_t load64(const std::byte* p) {
    std::uint64_t v;
    std::memcpy(&v, p, 8);
    return v;
}

// Index of the first zero byte of x (x has one): little-endian byte order.
unsigned first_zero_byte(std::uint64_t x) {
    constexpr std::uint64_t lo = 0x0101010101010101ull, hi = 0x8080808080808080ull;
    std::uint64_t m = (x - lo) & ~x & hi;  // lowest flagged byte is exact
    return static_cast<unsigned>(__builtin_ctzll(m)) / 8;
}

std::optional<std::size_t> encode_bytes(std::span<const std::byte> in, std::span<std::byte> dst) {
    static_assert(std::endian::native == std::endian::little, "word-at-a-time scan assumes little-endian");
    const std::byte* p = in.data();
    const std::size_t n = in.size();
    Out out{dst.data(), 0, dst.size()};
    std::size_t i = 0;
    while (i < n) {
        // Length of the run of p[i], up to kMaxRepeat.
        std::size_t run = 1;
        const std::uint64_t b = std::to_integer<std::uint64_t>(p[i]) * 0x0101010101010101ull;
        while (run < kMaxRepeat && i + run + 8 <= n) {
            std::uint64_t d = load64(p + i + run) ^ b;
            if (d) {
                run += static_cast<std::size_t>(__builtin_ctzll(d)) / 8;
                goto counted;
            }
            run += 8;
        }
        while (i + run < n && run < kMaxRepeat && p[i + run] == p[i]) ++run;
    counted:
        if (run > kMaxRepeat) run = kMaxRepeat;
        if (run >= 2) {
            if (!out.room(2)) return std::nullopt;
            out.put(std::byte(126 + run));
            out.put(p[i]);
            i += run;
            continue;
        }
        // Literal run: up to the first k > i with p[k] == p[k+1], at most kMaxLiteral.
        std::size_t k = i + 1;
        const std::size_t stop = std::min(n, i + kMaxLiteral);
        while (k < stop) {
            if (k + 9 <= n) {
                std::uint64_t x = load64(p + k) ^ load64(p + k + 1);
                constexpr std::uint64_t lo = 0x0101010101010101ull, hi = 0x8080808080808080ull;
                if (((x - lo) & ~x & hi) == 0) {
                    k += 8;
                    continue;
                }
                k += first_zero_byte(x);
                break;
            }
            if (k + 1 < n && p[k] == p[k + 1]) break;
            ++k;
        }
        std::size_t len = std::min(k, stop) - i;
        if (!out.room(1 + len)) return std::nullopt;
        out.put(std::byte(len - 1));
        out.put(p + i, len);
        i += len;
    }
    return out.n;
}

// Decodes packets of `in` into `out`. With `last`, the input must fill `out`
// exactly; without, a packet cut by the end of `in` is left for the next call.
// `ip` and `op` say how much was used and written (also on error).
template <std::size_t S>
std::optional<std::string> decode_impl(std::span<const std::byte> in, Sym<S> sym, std::span<std::byte> out,
                                       bool last, std::size_t& ip, std::size_t& op, std::size_t& bad,
                                       std::size_t op_base) {
    const std::size_t s = sym.size();
    const std::byte* src = in.data();
    std::byte* dst = out.data();
    ip = 0;
    op = 0;
    const std::size_t in_n = in.size(), out_n = out.size();
    while (ip < in_n) {
        const std::size_t ctl = std::to_integer<std::size_t>(src[ip]);
        if (ctl < 128) {
            std::size_t bytes = (ctl + 1) * s;
            if (bytes > in_n - ip - 1) {
                if (!last) break;
                bad = ip;
                return "literal run of " + std::to_string(ctl + 1) + " voxels reads past the end of the data";
            }
            if (bytes > out_n - op) {
                bad = ip;
                return "literal run overflows the frame";
            }
            std::memcpy(dst + op, src + ip + 1, bytes);
            ip += 1 + bytes;
            op += bytes;
        } else {
            std::size_t count = ctl - 126;
            if (s > in_n - ip - 1) {
                if (!last) break;
                bad = ip;
                return "repeat run reads past the end of the data";
            }
            if (count * s > out_n - op) {
                bad = ip;
                return "repeat run overflows the frame";
            }
            const std::byte* v = src + ip + 1;
            if constexpr (S == 1) {
                std::memset(dst + op, std::to_integer<int>(*v), count);
            } else {
                for (std::size_t k = 0; k < count; ++k) std::memcpy(dst + op + k * s, v, s);
            }
            ip += 1 + s;
            op += count * s;
        }
    }
    if (last && op != out_n) {
        bad = ip;
        return "data decodes to " + std::to_string(op_base + op) + " bytes, the frame needs " +
               std::to_string(op_base + out_n);
    }
    return std::nullopt;
}

}  // namespace

std::optional<std::size_t> encode_into(std::span<const std::byte> in, std::size_t symbol_size,
                                       std::span<std::byte> out) {
    if (symbol_size == 0 || in.size() % symbol_size != 0) return std::nullopt;
    switch (symbol_size) {
        case 1: return encode_bytes(in, out);
        case 2: return encode_impl(in, Sym<2>{2}, out);
        case 4: return encode_impl(in, Sym<4>{4}, out);
        default: return encode_impl(in, Sym<0>{symbol_size}, out);
    }
}

std::optional<std::size_t> encode_parts(std::span<const std::byte> in, std::size_t symbol_size,
                                        std::size_t max_out,
                                        const std::function<bool(std::span<const std::byte>)>& emit,
                                        const PreparePart& prepare) {
    if (symbol_size == 0 || in.size() % symbol_size != 0) return std::nullopt;
    const std::size_t part_bytes = std::max<std::size_t>(kPartBytes / symbol_size, 1) * symbol_size;
    const std::size_t parts = (in.size() + part_bytes - 1) / part_bytes;
    auto part_of = [&](std::size_t p) { return in.subspan(p * part_bytes, std::min(part_bytes, in.size() - p * part_bytes)); };
    const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
    const std::size_t threads = std::max<std::size_t>(1, std::min(parts, cores));
    // Buffers that encoders fill and the calling thread empties: as many as
    // there are threads and two more, so encoding runs ahead of the writes a
    // little. Plain new[] of the worst-case size: only the pages the code
    // takes are ever touched.
    const std::size_t cap = part_bytes + part_bytes / symbol_size + 1;
    std::vector<std::unique_ptr<std::byte[]>> buffers(threads + 2), inputs(prepare ? threads + 2 : 0);
    std::vector<std::size_t> free_buffers;
    for (std::size_t b = 0; b < buffers.size(); ++b) {
        buffers[b].reset(new std::byte[cap]);
        if (prepare) inputs[b].reset(new std::byte[part_bytes]);
        free_buffers.push_back(b);
    }
    struct Done {
        std::size_t buffer = 0;
        std::optional<std::size_t> size;
        bool ready = false;
    };
    std::vector<Done> done(parts);
    std::mutex m;
    std::condition_variable cv;
    std::size_t next_take = 0, next_emit = 0, total = 0;
    bool stop = false, failed = false;

    // Takes the next part if a buffer is free (lock held); false when none is to be had now.
    auto encode_next = [&](std::unique_lock<std::mutex>& lock) {
        if (stop || next_take == parts || free_buffers.empty()) return false;
        const std::size_t p = next_take++, b = free_buffers.back();
        free_buffers.pop_back();
        lock.unlock();
        std::span<const std::byte> part = part_of(p);
        if (prepare) {
            prepare(part, inputs[b].get());
            part = {inputs[b].get(), part.size()};
        }
        auto n = encode_into(part, symbol_size, {buffers[b].get(), cap});
        lock.lock();
        done[p] = {b, n, true};
        cv.notify_all();
        return true;
    };
    auto helper = [&] {
        std::unique_lock lock(m);
        while (!stop && next_take < parts)
            if (!encode_next(lock)) cv.wait(lock);
    };
    std::vector<std::thread> helpers;
    for (std::size_t t = 1; t < threads; ++t) {
        try {
            helpers.emplace_back(helper);
        } catch (const std::system_error&) {
            break;  // no more threads: the ones there are (and this one) do the rest
        }
    }
    {
        std::unique_lock lock(m);
        while (next_emit < parts && !stop) {
            if (done[next_emit].ready) {
                Done d = done[next_emit];
                if (!d.size || *d.size > max_out - total) {
                    stop = failed = true;
                    break;
                }
                lock.unlock();
                const bool ok = emit({buffers[d.buffer].get(), *d.size});
                lock.lock();
                total += *d.size;
                free_buffers.push_back(d.buffer);
                ++next_emit;
                if (!ok) stop = failed = true;
                cv.notify_all();
            } else if (!encode_next(lock)) {
                cv.wait(lock);
            }
        }
        stop = true;
        cv.notify_all();
    }
    for (auto& t : helpers) t.join();
    if (failed || next_emit != parts) return std::nullopt;
    return total;
}

std::optional<std::size_t> encode_streamed(std::span<const std::byte> in, std::size_t symbol_size,
                                           std::size_t max_out,
                                           const std::function<bool(std::span<const std::byte>)>& emit,
                                           std::size_t part_bytes) {
    if (symbol_size == 0 || in.size() % symbol_size != 0) return std::nullopt;
    // The encoder chooses the packet at symbol i from symbols i .. i + 128 and
    // whether they exist; a packet starting this far before a cut is chosen as
    // it would be without the cut.
    constexpr std::size_t kLookahead = kMaxRepeat + 1;
    const std::size_t s = symbol_size, n = in.size() / s;
    const std::size_t part = std::max(part_bytes / s, 2 * kLookahead);
    const std::size_t cap = part * s + part + 1;  // never more than a control byte per symbol
    std::unique_ptr<std::byte[]> code(new std::byte[cap]);  // only the pages the code takes are touched
    std::size_t at = 0, total = 0;
    while (at < n) {
        const std::size_t end = std::min(n, at + part);
        auto size = encode_into(in.subspan(at * s, (end - at) * s), s, {code.get(), cap});
        if (!size) return std::nullopt;
        std::size_t keep = *size, next = end;
        if (end < n) {  // keep the packets chosen as in one stream; the rest again next time
            std::size_t ip = 0, sym = at;
            while (ip < *size && sym + kLookahead <= end) {
                const std::size_t ctl = std::to_integer<std::size_t>(code[ip]);
                ip += ctl < 128 ? 1 + (ctl + 1) * s : 1 + s;
                sym += ctl < 128 ? ctl + 1 : ctl - 126;
            }
            keep = ip;
            next = sym;
        }
        if (keep > max_out - total) return std::nullopt;
        if (!emit({code.get(), keep})) return std::nullopt;
        total += keep;
        at = next;
    }
    return total;
}

std::optional<std::vector<std::byte>> encode(std::span<const std::byte> in, std::size_t symbol_size,
                                             std::size_t max_out) {
    // Never more than one control byte per symbol on top of the input.
    std::vector<std::byte> out(std::min(max_out, in.size() + in.size() / std::max<std::size_t>(symbol_size, 1) + 1));
    auto n = encode_into(in, symbol_size, out);
    if (!n) return std::nullopt;
    out.resize(*n);
    return out;
}

namespace {
std::optional<std::string> decode_any(std::span<const std::byte> in, std::size_t symbol_size,
                                      std::span<std::byte> out, bool last, std::size_t& ip, std::size_t& op,
                                      std::size_t& bad, std::size_t op_base = 0) {
    bad = 0;
    ip = op = 0;
    if (symbol_size == 0) return "symbol size 0";
    switch (symbol_size) {
        case 1: return decode_impl(in, Sym<1>{1}, out, last, ip, op, bad, op_base);
        case 2: return decode_impl(in, Sym<2>{2}, out, last, ip, op, bad, op_base);
        case 4: return decode_impl(in, Sym<4>{4}, out, last, ip, op, bad, op_base);
        default: return decode_impl(in, Sym<0>{symbol_size}, out, last, ip, op, bad, op_base);
    }
}
}  // namespace

std::optional<std::string> decode(std::span<const std::byte> in, std::size_t symbol_size,
                                  std::span<std::byte> out, std::size_t& bad_offset) {
    std::size_t ip = 0, op = 0;
    return decode_any(in, symbol_size, out, true, ip, op, bad_offset);
}

std::optional<std::string> Decoder::feed(std::span<const std::byte> in, bool last, std::size_t& used,
                                         std::size_t& bad_offset) {
    std::size_t op = 0, bad = 0;
    auto err = decode_any(in, symbol_size_, out_.subspan(out_pos_), last, used, op, bad, out_pos_);
    bad_offset = in_pos_ + bad;
    in_pos_ += used;
    out_pos_ += op;
    return err;
}

}  // namespace volio::rle
