// TIFF writer: one multi-page file in ImageJ's hyperstack layout (pages in
// channel, slice, frame order with ImageJ's description on the first page),
// so that Fiji and tifffile see the right z, t and c. 8-bit RGB is written as
// RGB pages (as ImageJ does); a single 8/16-bit channel with a 256/65536-entry
// lookup table as a palette image. BigTIFF when the file could pass 4 GiB.
// Pages go out in order, each strip written once from the volume's memory
// (uncompressed) or deflated on all cores, each IFD written once.
#include <algorithm>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include <libdeflate.h>


#include "formats/tiff/tiff.h"
#include "formats/tiff/tiff_client.h"
#include "formats/tiff/tiff_imagej.h"

namespace volio::tiff {

namespace {

// Classic TIFF offsets are 32-bit.
constexpr std::uint64_t kClassicLimit = std::uint64_t{1} << 32;
// libtiff's directory chain is capped near this (TIFF_MAX_DIR_COUNT).
constexpr std::uint64_t kMaxPages = std::uint64_t{1} << 20;
constexpr std::uint64_t kDeflateStripBytes = std::uint64_t{256} << 10;

Status unsupported(std::string msg) { return make_error(Errc::unsupported, "", std::nullopt, std::move(msg)); }

std::uint16_t bits_of(SampleType t) { return static_cast<std::uint16_t>(8 * sample_size(t)); }

std::uint16_t format_of(SampleType t) {
    return is_float(t) ? SAMPLEFORMAT_IEEEFP : is_signed(t) ? SAMPLEFORMAT_INT : SAMPLEFORMAT_UINT;
}

// ImageJ's unit text: printable, one line.
std::string clean_unit(const std::string& u) {
    std::string out;
    for (char c : u)
        if (c >= 0x20 && c < 0x7f && c != '=') out += c;
    return out.substr(0, 64);
}

std::string meta(const Spec& s, const std::string& key) {
    for (const auto& [k, v] : s.metadata)
        if (k == key) return v;
    return {};
}

// A lookup table that is exactly a TIFF colour map for this volume.
bool writes_palette(const Spec& s) {
    if (s.channel_count() != 1 || (s.type != SampleType::u8 && s.type != SampleType::u16)) return false;
    if (s.transfer_functions.size() != 1 || !s.transfer_functions[0].is_table()) return false;
    const auto& t = s.transfer_functions[0];
    if (t.table_entries() != (std::size_t{1} << bits_of(s.type))) return false;
    const Spec defaults = [&] {
        Spec d;
        d.type = s.type;
        d.reset_ranges();
        return d;
    }();
    if (s.channels[0].mapped != defaults.channels[0].mapped) return false;
    for (std::size_t i = 0; i < t.table_entries(); ++i)
        if (t.table[4 * i + 3] != 255) return false;
    return true;
}

bool writes_rgb(const Spec& s) { return s.type == SampleType::u8 && s.channel_count() == 3; }

// The pages and strips of a volume, as written.
struct Layout {
    bool deflate = false, predictor = false;
    std::uint64_t C = 1, Z = 1, T = 1, pages = 1;  // pages: c + C * (z + Z * t)
    std::uint32_t W = 0, H = 0, rows_per_strip = 0, strips = 1;  // strips per page
    std::uint16_t spp = 1;
    std::size_t bps = 1, pixel = 1, row = 1, voxel = 1, page_bytes = 0, slice_bytes = 0;
    std::uint64_t voxel_bytes = 0;
};

Layout layout(const Spec& s, bool deflate) {
    Layout L;
    const bool as_rgb = writes_rgb(s);
    L.deflate = deflate;
    L.predictor = deflate && !is_float(s.type) && sample_size(s.type) <= 2;
    L.C = as_rgb ? 1 : s.channel_count();
    L.Z = s.dims[2];
    L.T = s.frames;
    L.pages = L.C * L.Z * L.T;
    L.W = static_cast<std::uint32_t>(s.dims[0]);
    L.H = static_cast<std::uint32_t>(s.dims[1]);
    L.spp = as_rgb ? 3 : 1;
    L.bps = sample_size(s.type);
    L.pixel = L.bps * L.spp;
    L.row = L.pixel * L.W;
    L.voxel = s.bytes_per_voxel();
    L.page_bytes = L.row * L.H;
    L.slice_bytes = static_cast<std::size_t>(s.bytes_per_slice());
    L.voxel_bytes = s.bytes_per_frame() * s.frames;
    L.rows_per_strip = L.H;
    if (deflate && L.row > 0)
        L.rows_per_strip = static_cast<std::uint32_t>(std::clamp<std::uint64_t>(kDeflateStripBytes / L.row, 1, L.H));
    L.strips = L.rows_per_strip ? (L.H + L.rows_per_strip - 1) / L.rows_per_strip : 1;
    return L;
}

// BigTIFF when the largest file these pages can make does not fit 32-bit
// offsets: the voxels (Deflate: zlib's worst case), and per page an IFD with
// its out-of-line values (strip offsets and counts, a colour map), the first
// page's description.
bool big_tiff(const Spec& s, const Layout& L, bool palette, std::size_t description) {
    const std::uint64_t strip_bytes = std::uint64_t{L.rows_per_strip} * L.row;
    const std::uint64_t data =
        L.deflate ? L.voxel_bytes + L.pages * L.strips * (strip_bytes / 1000 + 64) : L.voxel_bytes;
    const std::uint64_t cmap = palette ? 3 * 2 * (std::uint64_t{1} << (8 * sample_size(s.type))) : 0;
    const std::uint64_t per_page = 512 + 8 * std::uint64_t{L.strips} + cmap;
    return data + L.pages * per_page + description + 4096 > kClassicLimit;
}

// Voxel bytes of page p's first row.
const std::byte* page_start(const Volume& v, const Layout& L, std::uint64_t p) {
    const std::uint64_t z = (p / L.C) % L.Z, t = p / (L.C * L.Z);
    return v.frames[t].data() + z * L.slice_bytes;
}

// Channel c of `rows` rows of interleaved voxels from `from`, as one-sample pixels.
void gather_rows(const Layout& L, const std::byte* from, std::size_t rows, std::uint64_t c, std::byte* to) {
    const std::size_t px = rows * L.W;
    for (std::size_t i = 0; i < px; ++i) std::memcpy(to + i * L.bps, from + i * L.voxel + c * L.bps, L.bps);
}

// TIFF's horizontal predictor (2) on `rows` rows in place: each sample minus
// the same sample of the pixel before it, in the sample's own width.
template <class T>
void difference_rows(std::byte* data, std::size_t rows, const Layout& L) {
    const std::size_t n = std::size_t{L.W} * L.spp;
    for (std::size_t r = 0; r < rows; ++r) {
        std::byte* row = data + r * L.row;
        for (std::size_t i = n; i-- > L.spp;) {
            T a, b;
            std::memcpy(&a, row + i * sizeof(T), sizeof(T));
            std::memcpy(&b, row + (i - L.spp) * sizeof(T), sizeof(T));
            a = static_cast<T>(a - b);
            std::memcpy(row + i * sizeof(T), &a, sizeof(T));
        }
    }
}

// What every page's IFD says.
struct Fields {
    std::uint16_t bits = 8, format = SAMPLEFORMAT_UINT, photometric = PHOTOMETRIC_MINISBLACK, res_unit = RESUNIT_NONE;
    double xres = 1, yres = 1;
    std::vector<std::uint16_t> cmap;  // 3 x n, palette pages
    std::string description;
};

void set_fields(TIFF* tif, const Layout& L, const Fields& f, bool first) {
    TIFFSetField(tif, TIFFTAG_SUBFILETYPE, 0);
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, L.W);
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, L.H);
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, f.bits);
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, L.spp);
    TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, f.format);
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, f.photometric);
    if (!f.cmap.empty()) {
        const std::size_t n = f.cmap.size() / 3;
        TIFFSetField(tif, TIFFTAG_COLORMAP, f.cmap.data(), f.cmap.data() + n, f.cmap.data() + 2 * n);
    }
    TIFFSetField(tif, TIFFTAG_COMPRESSION, L.deflate ? COMPRESSION_ADOBE_DEFLATE : COMPRESSION_NONE);
    if (L.predictor) TIFFSetField(tif, TIFFTAG_PREDICTOR, PREDICTOR_HORIZONTAL);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, L.rows_per_strip);
    TIFFSetField(tif, TIFFTAG_XRESOLUTION, f.xres);
    TIFFSetField(tif, TIFFTAG_YRESOLUTION, f.yres);
    TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, f.res_unit);
    if (first) {
        TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, f.description.c_str());
        TIFFSetField(tif, TIFFTAG_SOFTWARE, "volio");
    }
}

// Runs encode(i, thread, slot) for i = 0 .. n-1 on all cores and use(i, slot)
// on the calling thread in order of i, as each is ready (the calling thread
// encodes too while it waits). Item i owns slot i % slots from its encode to
// its use, so at most `slots` results are held. A false from either stops
// the rest; returns whether all n were used.
template <class Encode, class Use>
bool in_order_on_all_cores(std::size_t n, std::size_t threads, std::size_t slots, Encode&& encode, Use&& use) {
    std::mutex m;
    std::condition_variable cv;
    std::vector<char> ready(slots, 0), good(slots, 0);
    std::size_t next_take = 0, next_use = 0;
    bool stop = false;
    // Encodes the next item if one may be taken (lock held); false otherwise.
    auto take = [&](std::unique_lock<std::mutex>& lock, std::size_t thread) {
        if (stop || next_take == n || next_take >= next_use + slots) return false;
        const std::size_t i = next_take++;
        lock.unlock();
        const bool ok = encode(i, thread, i % slots);
        lock.lock();
        ready[i % slots] = 1;
        good[i % slots] = ok;
        cv.notify_all();
        return true;
    };
    std::vector<std::thread> helpers;
    for (std::size_t t = 1; t < threads; ++t) {
        try {
            helpers.emplace_back([&, t] {
                std::unique_lock lock(m);
                while (!stop && next_take < n)
                    if (!take(lock, t)) cv.wait(lock);
            });
        } catch (const std::system_error&) {
            break;  // fewer threads: the others (and this one) do the rest
        }
    }
    {
        std::unique_lock lock(m);
        while (next_use < n && !stop) {
            const std::size_t slot = next_use % slots;
            if (ready[slot]) {
                ready[slot] = 0;
                bool ok = good[slot];
                lock.unlock();
                ok = ok && use(next_use, slot);
                lock.lock();
                if (ok) ++next_use;
                else stop = true;
                cv.notify_all();
            } else if (!take(lock, 0)) {
                cv.wait(lock);
            }
        }
        stop = true;
        cv.notify_all();
    }
    for (auto& t : helpers) t.join();
    return next_use == n;
}

class TiffWriter final : public Writer {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options) {
            if (k == "compression") {
                if (v == "deflate" || v == "zip") deflate_ = true;
                else if (v == "none") deflate_ = false;
                else
                    return make_error(Errc::usage, "", std::nullopt,
                                      "TIFF: compression '" + v + "' is neither 'deflate' nor 'none'");
            } else {
                return make_error(Errc::usage, "", std::nullopt,
                                  "TIFF takes no option '" + k + "' (options: compression=deflate|none)");
            }
        }
        return Status::success();
    }

    Status accepts(const Spec& s) const override {
        for (int a = 0; a < 2; ++a)
            if (s.dims[a] > 0xffffffffu)
                return unsupported("TIFF pages hold at most 4294967295 pixels per side, the volume is " +
                                   std::to_string(s.dims[0]) + "x" + std::to_string(s.dims[1]));
        std::uint64_t pages = 0;
        if (!checked_mul(s.dims[2], s.frames, pages) || !checked_mul(pages, rgb(s) ? 1 : s.channel_count(), pages) ||
            pages > kMaxPages)
            return unsupported("the volume needs more than " + std::to_string(kMaxPages) +
                               " TIFF pages (slices x time steps x channels): pick frames with --frame");
        return Status::success();
    }

    std::vector<std::string> drops(const Spec& s) const override {
        unsigned keeps = keeps_spacing | keeps_frame_duration;
        if (writes_palette(s)) keeps |= keeps_transfer_functions;
        return unkept(s, keeps);
    }

    Status write(const Volume& v, Sink& out) override {
        const Spec& s = v.spec;
        VOLIO_TRY(accepts(s));
        if (v.frames.size() != s.frames)
            return make_error(Errc::internal, out.name(), std::nullopt, "volume has fewer frame buffers than frames");
        const Layout L = layout(s, deflate_);
        const Fields fields = page_fields(s);
        const std::string mode = big_tiff(s, L, !fields.cmap.empty(), fields.description.size()) ? "w8" : "w";

        // Straight into the Sink when it can seek; else assembled in memory.
        std::unique_ptr<SinkTiff> st;
        std::unique_ptr<MemoryTiff> mt;
        TIFF* tif = nullptr;
        if (out.seekable()) {
            auto r = SinkTiff::create(out, mode.c_str());
            if (!r) return r.take_error();
            st = std::move(*r);
            tif = st->get();
        } else {
            const std::uint64_t expected = L.deflate ? L.voxel_bytes / 2 : L.voxel_bytes + L.pages * 512 + (64u << 10);
            auto r = MemoryTiff::create(out.name(), mode.c_str(), expected);
            if (!r) return r.take_error();
            mt = std::move(*r);
            tif = mt->get();
        }
        Messages& messages = st ? st->messages() : mt->messages();
        auto failed = [&](const std::string& what) -> Error {
            if (st && st->io_error()) return *st->io_error();
            return make_error(Errc::output_failed, out.name(), std::nullopt,
                              what + " (libtiff: " + messages.last_error("no reason given") + ")");
        };
        auto page_name = [&](std::uint64_t p) { return "page " + std::to_string(p + 1); };

        auto finish_page = [&](std::uint64_t p) -> Status {
            if (st) st->directory_begins();
            const bool ok = TIFFWriteDirectory(tif);
            if (st) st->directory_ends();
            if (!ok) return failed("cannot finish " + page_name(p));
            return Status::success();
        };

        if (!L.deflate) {
            // One strip per page, straight from the volume's memory; a channel
            // page of interleaved voxels is gathered first.
            std::vector<std::byte> gathered;
            for (std::uint64_t p = 0; p < L.pages; ++p) {
                set_fields(tif, L, fields, p == 0);
                const std::byte* from = page_start(v, L, p);
                if (L.voxel != L.pixel) {
                    gathered.resize(L.page_bytes);
                    gather_rows(L, from, L.H, p % L.C, gathered.data());
                    from = gathered.data();
                }
                if (TIFFWriteRawStrip(tif, 0, const_cast<std::byte*>(from), static_cast<tmsize_t>(L.page_bytes)) < 0)
                    return failed("cannot write " + page_name(p));
                VOLIO_TRY(finish_page(p));
            }
        } else {
            // Strips in file order, deflated on all cores, each written as it is ready.
            const std::size_t cores = std::max(1u, std::thread::hardware_concurrency());
            const std::uint64_t total = L.pages * L.strips;
            const std::size_t threads = static_cast<std::size_t>(std::min<std::uint64_t>(cores, total));
            const std::size_t slots = 2 * threads + 2;
            const std::size_t strip_bytes = std::size_t{L.rows_per_strip} * L.row;
            struct Slot {
                std::vector<std::byte> in, out;
                std::size_t size = 0;
            };
            std::vector<Slot> slot(slots);
            // libdeflate (libtiff's own Deflate encoder here): whole strips at once,
            // at level 6 about twice zlib's speed, and smaller.
            struct FreeCompressor {
                void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
            };
            std::vector<std::unique_ptr<libdeflate_compressor, FreeCompressor>> compressors(threads);
            for (auto& c : compressors) {
                c.reset(libdeflate_alloc_compressor(6));
                if (!c) return make_error(Errc::output_failed, out.name(), std::nullopt, "out of memory for a Deflate encoder");
            }
            auto encode = [&](std::size_t i, std::size_t thread, std::size_t k) {
                const std::uint64_t p = i / L.strips;
                const std::uint32_t y0 = static_cast<std::uint32_t>(i % L.strips) * L.rows_per_strip;
                const std::size_t rows = std::min(L.rows_per_strip, L.H - y0);
                const std::byte* from = page_start(v, L, p) + std::size_t{y0} * L.W * L.voxel;
                Slot& sl = slot[k];
                sl.in.resize(strip_bytes);  // once per slot: the pages are touched once
                if (L.voxel != L.pixel) gather_rows(L, from, rows, p % L.C, sl.in.data());
                else std::memcpy(sl.in.data(), from, rows * L.row);
                if (L.predictor) {
                    if (L.bps == 1) difference_rows<std::uint8_t>(sl.in.data(), rows, L);
                    else difference_rows<std::uint16_t>(sl.in.data(), rows, L);
                }
                libdeflate_compressor* c = compressors[thread].get();
                sl.out.resize(std::max(sl.out.size(), libdeflate_zlib_compress_bound(c, strip_bytes)));
                sl.size = libdeflate_zlib_compress(c, sl.in.data(), rows * L.row, sl.out.data(), sl.out.size());
                return sl.size > 0;
            };
            Status status;
            auto use = [&](std::size_t i, std::size_t k) {
                const std::uint64_t p = i / L.strips;
                const std::uint32_t strip = static_cast<std::uint32_t>(i % L.strips);
                if (strip == 0) set_fields(tif, L, fields, p == 0);
                if (TIFFWriteRawStrip(tif, strip, slot[k].out.data(), static_cast<tmsize_t>(slot[k].size)) < 0) {
                    status = failed("cannot write " + page_name(p));
                    return false;
                }
                if (strip + 1 == L.strips) status = finish_page(p);
                return status.ok();
            };
            if (!in_order_on_all_cores(static_cast<std::size_t>(total), threads, slots, encode, use))
                return status.ok() ? Status(failed("cannot deflate a strip")) : status;
        }
        if (st ? !st->close() : !mt->close()) return failed("cannot finish the file");
        if (mt) return out.write(mt->bytes());
        return Status::success();
    }

private:
    static bool rgb(const Spec& s) { return writes_rgb(s); }

    static Fields page_fields(const Spec& s) {
        Fields f;
        const bool palette = writes_palette(s);
        f.bits = bits_of(s.type);
        f.format = format_of(s.type);
        f.photometric = rgb(s) ? PHOTOMETRIC_RGB : palette ? PHOTOMETRIC_PALETTE : PHOTOMETRIC_MINISBLACK;
        std::string unit = clean_unit(meta(s, "unit"));
        if (unit.empty()) unit = "mm";  // the model's unit
        f.res_unit = unit == "inch" ? RESUNIT_INCH : unit == "cm" ? RESUNIT_CENTIMETER : RESUNIT_NONE;
        f.xres = 1.0 / s.spacing[0];
        f.yres = 1.0 / s.spacing[1];
        const std::uint64_t C = rgb(s) ? 1 : s.channel_count();
        f.description = imagej_description(C, s.dims[2], s.frames, s.spacing[2], unit, s.frame_duration);
        if (palette) {
            const auto& t = s.transfer_functions[0];
            const std::size_t n = t.table_entries();
            f.cmap.resize(3 * n);
            for (std::size_t i = 0; i < n; ++i)
                for (int k = 0; k < 3; ++k) f.cmap[k * n + i] = static_cast<std::uint16_t>(t.table[4 * i + k] * 257u);
        }
        return f;
    }

    bool deflate_ = false;
};

}  // namespace

std::unique_ptr<Writer> make_writer() { return std::make_unique<TiffWriter>(); }

}  // namespace volio::tiff
