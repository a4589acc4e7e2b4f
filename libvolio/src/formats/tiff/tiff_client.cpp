#include "formats/tiff/tiff_client.h"

#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <limits>
#include <mutex>

#include "volio/limits.h"

namespace volio::tiff {

namespace {

constexpr std::size_t kMaxMessages = 32;

// libtiff prints through process-wide handlers unless a handle has its own; a
// library must not write to stderr, so those are switched off once. Every
// handle opened here has per-handle handlers that keep the messages.
void silence_global_handlers() {
    static std::once_flag once;
    std::call_once(once, [] {
        TIFFSetErrorHandler(nullptr);
        TIFFSetWarningHandler(nullptr);
    });
}

std::string format_message(const char* module, const char* fmt, va_list ap) {
    char text[512];
    std::vsnprintf(text, sizeof text, fmt, ap);
    std::string m = module && *module ? std::string(module) + ": " : std::string();
    return m + text;
}

int on_error(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
    auto* m = static_cast<Messages*>(user);
    if (m->errors.size() < kMaxMessages) m->errors.push_back(format_message(module, fmt, ap));
    return 1;  // handled: the global handler is not called
}

int on_warning(TIFF*, void* user, const char* module, const char* fmt, va_list ap) {
    auto* m = static_cast<Messages*>(user);
    if (m->warnings.size() < kMaxMessages) m->warnings.push_back(format_message(module, fmt, ap));
    return 1;
}

struct Options {
    TIFFOpenOptions* o = TIFFOpenOptionsAlloc();
    ~Options() { TIFFOpenOptionsFree(o); }
};

// --- reading from a Source -------------------------------------------------

tmsize_t source_read(thandle_t h, void* buf, tmsize_t n) {
    auto* t = static_cast<SourceTiff*>(h);
    if (n <= 0) return 0;
    auto r = t->read_at(t->pos, {static_cast<std::byte*>(buf), static_cast<std::size_t>(n)});
    if (!r) {
        t->set_io_error(r.take_error());
        return -1;
    }
    t->pos += *r;
    return static_cast<tmsize_t>(*r);
}

tmsize_t no_write(thandle_t, void*, tmsize_t) { return -1; }

toff_t seek_to(std::uint64_t& pos, std::uint64_t size, toff_t off, int whence) {
    std::uint64_t base = whence == SEEK_CUR ? pos : whence == SEEK_END ? size : 0;
    std::uint64_t to = 0;
    // libtiff passes negative relative offsets as huge unsigned values.
    if (whence != SEEK_SET && static_cast<std::int64_t>(off) < 0) {
        std::uint64_t back = static_cast<std::uint64_t>(-static_cast<std::int64_t>(off));
        if (back > base) return static_cast<toff_t>(-1);
        to = base - back;
    } else if (!checked_add(base, off, to)) {
        return static_cast<toff_t>(-1);
    }
    pos = to;
    return to;
}

toff_t source_seek(thandle_t h, toff_t off, int whence) {
    auto* t = static_cast<SourceTiff*>(h);
    return seek_to(t->pos, t->source().size(), off, whence);
}

int no_close(thandle_t) { return 0; }

toff_t source_size(thandle_t h) { return static_cast<SourceTiff*>(h)->source().size(); }

// Memory sources are "mapped": libtiff then copies uncompressed strips
// straight from the buffer.
int source_map(thandle_t h, void** base, toff_t* size) {
    auto mem = static_cast<SourceTiff*>(h)->source().memory();
    if (mem.empty()) return 0;
    *base = const_cast<std::byte*>(mem.data());
    *size = mem.size();
    return 1;
}

void source_unmap(thandle_t, void*, toff_t) {}

}  // namespace

Result<std::size_t> SourceTiff::read_at(std::uint64_t at, std::span<std::byte> dst) {
    if (dst.size() > window_.size() / 2 || !src_->memory().empty()) return src_->read_some(at, dst);
    if (at < window_at_ || at - window_at_ + dst.size() > window_size_) {
        auto r = src_->read_some(at, window_);
        if (!r) return r.take_error();
        window_at_ = at;
        window_size_ = *r;
    }
    const auto from = static_cast<std::size_t>(at - window_at_);
    const std::size_t k = std::min(dst.size(), window_size_ - from);
    std::memcpy(dst.data(), window_.data() + from, k);
    return k;
}

namespace {

// --- writing into memory ---------------------------------------------------

tmsize_t memory_read(thandle_t h, void* buf, tmsize_t n) {
    auto* t = static_cast<MemoryTiff*>(h);
    auto& b = t->buffer();
    if (n <= 0 || t->pos >= b.size()) return 0;
    std::size_t k = std::min<std::uint64_t>(static_cast<std::uint64_t>(n), b.size() - t->pos);
    std::memcpy(buf, b.data() + t->pos, k);
    t->pos += k;
    return static_cast<tmsize_t>(k);
}

tmsize_t memory_write(thandle_t h, void* buf, tmsize_t n) {
    auto* t = static_cast<MemoryTiff*>(h);
    auto& b = t->buffer();
    if (n <= 0) return 0;
    std::uint64_t end = 0;
    if (!checked_add(t->pos, static_cast<std::uint64_t>(n), end) ||
        end > std::numeric_limits<std::size_t>::max() / 2)
        return -1;
    try {
        if (end > b.size()) {
            if (end > b.capacity()) b.reserve(std::max<std::size_t>(end, b.capacity() * 2));
            b.resize(end);
        }
    } catch (const std::bad_alloc&) {
        return -1;
    }
    std::memcpy(b.data() + t->pos, buf, static_cast<std::size_t>(n));
    t->pos = end;
    return n;
}

toff_t memory_seek(thandle_t h, toff_t off, int whence) {
    auto* t = static_cast<MemoryTiff*>(h);
    return seek_to(t->pos, t->buffer().size(), off, whence);
}

toff_t memory_size(thandle_t h) { return static_cast<MemoryTiff*>(h)->buffer().size(); }

int no_map(thandle_t, void**, toff_t*) { return 0; }

// --- writing into a seekable Sink -------------------------------------------

// libtiff reads back only the last IFD (to link the next one), which SinkTiff
// keeps; any other read is a failure, not a silent zero.
tmsize_t sink_read(thandle_t h, void* buf, tmsize_t n) {
    auto* t = static_cast<SinkTiff*>(h);
    if (n <= 0) return 0;
    return t->get(static_cast<std::byte*>(buf), static_cast<std::size_t>(n)) ? n : -1;
}

tmsize_t sink_write(thandle_t h, void* buf, tmsize_t n) {
    auto* t = static_cast<SinkTiff*>(h);
    if (n <= 0) return 0;
    if (auto st = t->put({static_cast<const std::byte*>(buf), static_cast<std::size_t>(n)}); !st) {
        t->set_io_error(st.error());
        return -1;
    }
    return n;
}

toff_t sink_seek(thandle_t h, toff_t off, int whence) {
    auto* t = static_cast<SinkTiff*>(h);
    return seek_to(t->pos, t->size(), off, whence);
}

toff_t sink_size(thandle_t h) { return static_cast<SinkTiff*>(h)->size(); }

}  // namespace

std::string Messages::last_error(const std::string& fallback) const {
    return errors.empty() ? fallback : errors.back();
}

Result<std::unique_ptr<SourceTiff>> SourceTiff::open(const Source& src, std::uint64_t max_alloc) {
    silence_global_handlers();
    std::unique_ptr<SourceTiff> t(new SourceTiff(src));
    Options opts;
    TIFFOpenOptionsSetMaxSingleMemAlloc(
        opts.o, static_cast<tmsize_t>(std::min<std::uint64_t>(max_alloc, std::numeric_limits<tmsize_t>::max())));
    TIFFOpenOptionsSetErrorHandlerExtR(opts.o, on_error, &t->messages_);
    TIFFOpenOptionsSetWarningHandlerExtR(opts.o, on_warning, &t->messages_);
    // r: read; c: no strip chopping (one read per uncompressed strip, into our
    // buffer); O: strip offsets and counts loaded on demand, so that a forged
    // count allocates nothing.
    t->tif_ = TIFFClientOpenExt(src.name().c_str(), "rcO", t.get(), source_read, no_write, source_seek,
                                no_close, source_size, source_map, source_unmap, opts.o);
    if (!t->tif_) {
        if (t->io_error_) return *t->io_error_;
        return src.error(Errc::corrupt, 0, "not a readable TIFF (libtiff: " +
                                               t->messages_.last_error("no reason given") + ")");
    }
    return t;
}

SourceTiff::~SourceTiff() {
    if (tif_) TIFFClose(tif_);
}

Result<std::unique_ptr<MemoryTiff>> MemoryTiff::create(const std::string& name, const char* mode,
                                                      std::uint64_t expected_bytes) {
    silence_global_handlers();
    std::unique_ptr<MemoryTiff> t(new MemoryTiff());
    try {
        t->bytes_.reserve(static_cast<std::size_t>(expected_bytes));
    } catch (const std::exception&) {
        return make_error(Errc::output_failed, name, std::nullopt,
                          "cannot hold " + std::to_string(expected_bytes) + " bytes of TIFF in memory");
    }
    Options opts;
    TIFFOpenOptionsSetErrorHandlerExtR(opts.o, on_error, &t->messages_);
    TIFFOpenOptionsSetWarningHandlerExtR(opts.o, on_warning, &t->messages_);
    t->tif_ = TIFFClientOpenExt(name.c_str(), mode, t.get(), memory_read, memory_write, memory_seek,
                                no_close, memory_size, no_map, source_unmap, opts.o);
    if (!t->tif_)
        return make_error(Errc::internal, name, std::nullopt,
                          "libtiff cannot start a file: " + t->messages_.last_error("no reason given"));
    return t;
}

bool MemoryTiff::close() {
    if (!tif_) return true;
    std::size_t before = messages_.errors.size();
    TIFFClose(tif_);
    tif_ = nullptr;
    return messages_.errors.size() == before;
}

MemoryTiff::~MemoryTiff() {
    if (tif_) TIFFClose(tif_);
}

Result<std::unique_ptr<SinkTiff>> SinkTiff::create(Sink& out, const char* mode) {
    silence_global_handlers();
    if (!out.seekable())
        return make_error(Errc::internal, out.name(), std::nullopt, "a TIFF is written straight only to a seekable output");
    std::unique_ptr<SinkTiff> t(new SinkTiff(out));
    Options opts;
    TIFFOpenOptionsSetErrorHandlerExtR(opts.o, on_error, &t->messages_);
    TIFFOpenOptionsSetWarningHandlerExtR(opts.o, on_warning, &t->messages_);
    t->tif_ = TIFFClientOpenExt(out.name().c_str(), mode, t.get(), sink_read, sink_write, sink_seek, no_close,
                                sink_size, no_map, source_unmap, opts.o);
    if (!t->tif_) {
        if (t->io_error_) return *t->io_error_;
        return make_error(Errc::internal, out.name(), std::nullopt,
                          "libtiff cannot start a file: " + t->messages_.last_error("no reason given"));
    }
    t->in_directory_ = false;  // the header is kept; the first page's strips are not
    return t;
}

// Bytes at `pos`. Small writes (IFDs, their values, small strips) gather in
// a tail of up to 1 MiB, where libtiff's going back (an IFD placed before its
// values, the link from the last IFD) costs a memcpy, not a seek of the Sink;
// big strips at the end go to the Sink as they are. A gap before the bytes
// (libtiff aligns IFDs to even offsets) is zeros until libtiff fills it.
Status SinkTiff::put(std::span<const std::byte> bytes) {
    constexpr std::size_t kTailBytes = std::size_t{1} << 20, kBigWrite = std::size_t{64} << 10;
    // Kept copies see the overwrite too (the link written into the last IFD).
    for (auto* list : {&previous_, &current_})
        for (auto& k : *list) {
            const std::uint64_t lo = std::max(pos, k.offset);
            const std::uint64_t hi = std::min(pos + bytes.size(), k.offset + k.bytes.size());
            if (lo < hi) std::memcpy(k.bytes.data() + (lo - k.offset), bytes.data() + (lo - pos), hi - lo);
        }
    if (in_directory_) current_.push_back({pos, {bytes.begin(), bytes.end()}});
    const std::uint64_t tail_at = out_->written() - base_;  // where tail_ starts in the TIFF
    if (bytes.size() >= kBigWrite && pos >= tail_at + tail_.size()) {
        tail_.resize(static_cast<std::size_t>(pos - tail_at));  // zeros up to pos
        VOLIO_TRY(flush_tail());
        VOLIO_TRY(out_->write(bytes));
        pos += bytes.size();
        return Status::success();
    }
    if (pos < tail_at) {  // before the tail: already in the Sink
        const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(bytes.size(), tail_at - pos));
        VOLIO_TRY(out_->overwrite(base_ + pos, bytes.first(k)));
        pos += k;
        bytes = bytes.subspan(k);
    }
    if (!bytes.empty()) {
        const std::size_t at = static_cast<std::size_t>(pos - tail_at);
        if (at + bytes.size() > tail_.size()) tail_.resize(at + bytes.size());
        std::memcpy(tail_.data() + at, bytes.data(), bytes.size());
        pos += bytes.size();
    }
    if (tail_.size() >= kTailBytes) VOLIO_TRY(flush_tail());
    return Status::success();
}

Status SinkTiff::flush_tail() {
    if (tail_.empty()) return Status::success();
    VOLIO_TRY(out_->write(tail_));
    tail_.clear();
    return Status::success();
}

void SinkTiff::directory_begins() {
    previous_ = std::move(current_);
    current_.clear();
    in_directory_ = true;
}

bool SinkTiff::get(std::byte* to, std::size_t n) {
    for (auto* list : {&current_, &previous_})
        for (auto k = list->rbegin(); k != list->rend(); ++k)
            if (pos >= k->offset && n <= k->bytes.size() && pos - k->offset <= k->bytes.size() - n) {
                std::memcpy(to, k->bytes.data() + (pos - k->offset), n);
                pos += n;
                return true;
            }
    return false;
}

bool SinkTiff::close() {
    if (!tif_) return !io_error_;
    std::size_t before = messages_.errors.size();
    TIFFClose(tif_);
    tif_ = nullptr;
    if (!io_error_)
        if (auto st = flush_tail(); !st) set_io_error(st.error());
    return messages_.errors.size() == before && !io_error_;
}

SinkTiff::~SinkTiff() {
    if (tif_) TIFFClose(tif_);
}

}  // namespace volio::tiff
