// The DICOM reader: one file (single- or multi-frame), a folder of series, or
// a DICOMDIR. open() reads headers only; read_frame() decodes the images, a
// series' slices on all cores.
#include <algorithm>
#include <cmath>
#include <optional>
#include <map>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dcfilefo.h"

#include "formats/dicom/dicom.h"

namespace volio::dicom {

namespace {

bool truthy(const std::string& v) { return v.empty() || v == "1" || v == "true" || v == "yes" || v == "on"; }

std::string compression_of(const SliceHeader& h) {
    const std::string& uid = h.transfer_syntax_uid;
    if (!h.encapsulated) return uid == "1.2.840.10008.1.2.1.99" ? "deflate" : "none";
    if (uid == "1.2.840.10008.1.2.5") return "rle";
    if (uid == "1.2.840.10008.1.2.4.80" || uid == "1.2.840.10008.1.2.4.81") return "jpeg-ls";
    if (h.jpeg2000) return "jpeg2000";
    if (uid.rfind("1.2.840.10008.1.2.4.", 0) == 0) return "jpeg";
    return "encapsulated";
}

// Why the pixels are not the original's: a lossy transfer syntax, or
// LossyImageCompression "01" (a lossy step before, e.g. JPEG 2000 irreversible);
// empty when neither.
std::string lossy_reason(const SliceHeader& h) {
    const std::string& uid = h.transfer_syntax_uid;
    // Lossy by definition: JPEG baseline and extended, JPEG-LS near-lossless, MPEG.
    // (JPEG 2000 and HTJ2K may be either: for them the attribute tells.)
    static const char* const kLossy[] = {"1.2.840.10008.1.2.4.50",  "1.2.840.10008.1.2.4.51",
                                         "1.2.840.10008.1.2.4.81",  "1.2.840.10008.1.2.4.100",
                                         "1.2.840.10008.1.2.4.101", "1.2.840.10008.1.2.4.102",
                                         "1.2.840.10008.1.2.4.103"};
    for (const char* l : kLossy)
        if (uid == l) return "transfer syntax " + h.transfer_syntax_name;
    for (const auto& [k, v] : h.metadata)
        if (k == "dicom.LossyImageCompression" && v == "01") {
            std::string method;
            for (const auto& [k2, v2] : h.metadata)
                if (k2 == "dicom.LossyImageCompressionMethod") method = " (" + v2 + ")";
            return "LossyImageCompression 01" + method;
        }
    return {};
}

std::string num(double d) {
    char b[32];
    std::snprintf(b, sizeof b, "%.10g", d);
    return b;
}

bool same_orientation(const std::array<double, 6>& a, const std::array<double, 6>& b) {
    for (int i = 0; i < 6; ++i)
        if (std::fabs(a[static_cast<std::size_t>(i)] - b[static_cast<std::size_t>(i)]) > 1e-4) return false;
    return true;
}

class DicomReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        for (const auto& [k, v] : options) {
            if (k == "series") series_ = v;
            else if (k == "allow-irregular") allow_irregular_ = truthy(v);
            else if (k == "rescale") rescale_ = truthy(v);
            else if (k == "invert-monochrome1") invert_ = truthy(v);
            else if (k == "show-phi") show_phi_ = truthy(v);
        }
        return Status::success();
    }

    Result<Spec> open(const Source& src, const Limits& limits) override {
        name_ = src.name();
        Result<Loaded> l = Error{};
        if (!src.memory().empty()) {
            l = load_memory(src.memory(), name_);
        } else if (!src.path().empty()) {
            l = load_path(src.path());
        } else {
            if (src.size() > limits.max_total_bytes)
                return make_error(Errc::limit_exceeded, name_, std::nullopt, "input larger than the memory limit");
            bytes_.resize(static_cast<std::size_t>(src.size()));
            VOLIO_TRY(src.read_exact(0, bytes_, "DICOM file"));
            l = load_memory(bytes_, name_);
        }
        if (!l) return l.take_error();
        auto h = read_header(*l->dataset(), name_, show_phi_);
        if (!h) return h.take_error();
        if (h->is_dicomdir) {
            auto files = dicomdir_files(*l->dataset(), src.path());
            if (!files) return files.take_error();
            auto series = scan_files(*files, limits, show_phi_, skipped_, /*strict=*/false);
            if (!series) return series.take_error();
            return open_series(std::move(*series), limits);
        }
        single_ = std::move(*l);
        headers_.push_back(std::move(*h));
        return finish(limits, src.size());
    }

    Result<Spec> open_path(const std::string& path, const Limits& limits) override {
        name_ = path;
        auto series = scan_folder(path, limits, show_phi_, skipped_);
        if (!series) return series.take_error();
        return open_series(std::move(*series), limits);
    }

    Result<Spec> open_files(const std::vector<std::string>& paths, const Limits& limits) override {
        name_ = paths.empty() ? std::string() : paths.front();
        // Sorted as a folder's files are, so that the order given does not matter.
        std::vector<std::string> files = paths;
        std::sort(files.begin(), files.end());
        for (std::size_t i = 1; i < files.size(); ++i)
            if (files[i] == files[i - 1])
                return make_error(Errc::usage, files[i], std::nullopt, "named twice in the list of files");
        auto series = scan_files(files, limits, show_phi_, skipped_, /*strict=*/true);
        if (!series) return series.take_error();
        files_named_ = files.size();
        return open_series(std::move(*series), limits);
    }

    std::vector<std::string> input_files() const override {
        std::vector<std::string> files;
        for (const SliceHeader& h : headers_)
            if (!h.file.empty()) files.push_back(h.file);
        return files;
    }

    std::vector<Part> parts() const override {
        std::vector<Part> out;
        for (std::size_t i = 0; i < unchosen_.size(); ++i) {
            const auto number = series_number(unchosen_[i]);
            std::string place(1, '#');
            place += std::to_string(i + 1);
            out.push_back({"series", unchosen_[i].uid, {{"series", place}},
                           number ? std::to_string(*number) : std::string()});
        }
        return out;
    }

    Result<OpenedPart> open_part(std::size_t i, const Limits& limits) override {
        if (i >= unchosen_.size()) return make_error(Errc::internal, name_, std::nullopt, "open_part: no such part");
        auto r = std::make_unique<DicomReader>();
        // Of files named one by one, the part is named by its own first file (its
        // errors then point into it); a folder's or DICOMDIR's parts keep its name.
        r->name_ = files_named_ && !unchosen_[i].slices.empty() ? unchosen_[i].slices.front().file : name_;
        r->allow_irregular_ = allow_irregular_;
        r->rescale_ = rescale_;
        r->invert_ = invert_;
        r->show_phi_ = show_phi_;
        r->skipped_ = skipped_;
        auto spec = r->open_series(unchosen_, limits, i);
        if (!spec) return spec.take_error();
        return OpenedPart{std::move(r), std::move(*spec)};
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        return read_slices(frame, 0, spec_.dims[2], out);
    }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1, std::span<std::byte> out) override {
        if (z1 < z0 || z1 > spec_.dims[2])
            return make_error(Errc::internal, name_, std::nullopt, "read_slices: bad range");
        return read_list(frame, z1 - z0, [z0](std::uint64_t i) { return z0 + i; }, out);
    }

    // Every slice is an image of its own (a file, or a frame of one).
    bool random_access_slices(std::uint64_t) const override { return true; }

    Status read_slice_list(std::uint64_t frame, std::span<const std::uint64_t> zs, std::span<std::byte> out) override {
        for (std::uint64_t z : zs)
            if (z >= spec_.dims[2]) return make_error(Errc::internal, name_, std::nullopt, "read_slice_list: bad slice");
        return read_list(frame, zs.size(), [zs](std::uint64_t i) { return zs[i]; }, out);
    }

private:
    // Slices z_at(0), ..., z_at(n - 1) of a frame into `out`, in that order.
    template <class ZAt>
    Status read_list(std::uint64_t frame, std::uint64_t n, ZAt z_at, std::span<std::byte> out) {
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (frame >= spec_.frames || out.size() != n * slice)
            return make_error(Errc::internal, name_, std::nullopt, "read_slices: bad range");
        auto image = [&](std::uint64_t i) { return geometry_.order[frame * spec_.dims[2] + z_at(i)]; };
        auto target = [&](std::uint64_t i) { return out.subspan(i * slice, slice); };
        // The file's plan with the image's own slope and intercept.
        auto plan_of = [&](const Place& p) {
            PixelPlan plan = plans_[p.source];
            if (plan.apply_rescale) {
                const auto r = p.values->rescale.value_or(std::pair{1.0, 0.0});
                plan.slope = r.first;
                plan.intercept = r.second;
            }
            return plan;
        };
        if (single_.file) {
            for (std::uint64_t i = 0; i < n; ++i)
                VOLIO_TRY(decode_frame(*single_.dataset(), headers_[0], plan_of(image(i)), image(i).frame, target(i), name_));
            return Status::success();
        }
        // One file per slice: decode them on all cores.
        return parallel_for(n, [&](std::size_t i) -> Status {
            const Place p = image(i);
            const SliceHeader& h = headers_[p.source];
            const PixelPlan plan = plan_of(p);
            if (h.pixel_offset) return read_native_frame(h, plan, p.frame, target(i));
            auto l = load_path(h.file);
            if (!l) return l.take_error();
            return decode_frame(*l->dataset(), h, plan, p.frame, target(i), h.file);
        });
    }

    // `chosen`: the series open_part() asks for; else the option `series` picks one,
    // or the input must hold only one.
    Result<Spec> open_series(std::vector<SeriesEntry> series, const Limits& limits,
                             std::optional<std::size_t> chosen = std::nullopt) {
        if (series.empty()) return make_error(Errc::unknown_format, name_, std::nullopt, "no DICOM image found");
        std::size_t pick = 0;
        if (chosen) {
            pick = *chosen;
        } else if (!series_.empty()) {
            auto p = pick_series(series, series_, name_);
            if (!p) return p.take_error();
            pick = *p;
        } else if (series.size() > 1) {
            unchosen_ = series;  // parts(): the caller may open each on its own
            // Files named one by one are one input here (converters/USAGE.md "Inputs"): say so.
            const std::string what = files_named_ ? "the " + std::to_string(files_named_) +
                                                        " files named are one input and hold "
                                                  : std::string();
            return make_error(Errc::usage, name_, std::nullopt,
                              what + std::to_string(series.size()) +
                                  " series; pick one with --series N (its SeriesNumber), --series '#K' (the K-th "
                                  "in this list) or --series UID:" + series_list(series));
        }
        headers_ = std::move(series[pick].slices);
        for (auto& f : skipped_) note(f.code, std::nullopt, f.message);
        return finish(limits, 0);
    }

    // Everything after the headers: consistency, geometry, pixel plan, spec, gate.
    Result<Spec> finish(const Limits& limits, std::uint64_t source_bytes) {
        const SliceHeader& h0 = headers_.front();
        auto fail = [&](Errc c, std::string m) { return make_error(c, name_, std::nullopt, std::move(m)); };
        // Mixed sizes or pixel formats cannot share one grid.
        for (const SliceHeader& h : headers_) {
            if (!(h.px == h0.px)) {
                std::map<std::string, std::size_t> sizes;
                // Every field that can differ, so that the groups listed differ visibly.
                for (const SliceHeader& x : headers_)
                    ++sizes[std::to_string(x.px.cols) + "x" + std::to_string(x.px.rows) + " " +
                            std::to_string(x.px.bits_allocated) + "-bit (" + std::to_string(x.px.bits_stored) +
                            " stored, high bit " + std::to_string(x.px.high_bit) + ") " +
                            (x.px.is_signed ? "signed " : "") + std::to_string(x.px.samples) + "-sample " +
                            (x.px.planar ? "planar " : "") + (x.px.float_bits ? "float " : "") +
                            x.px.photometric_text];
                std::string list;
                for (const auto& [k, n] : sizes) {
                    if (!list.empty()) list += ", ";
                    list += k + " (" + std::to_string(n) + ")";
                }
                return fail(Errc::unsupported, "mixed image sizes or pixel formats in one series: " + list);
            }
            if (h.orientation && h0.orientation && !same_orientation(*h.orientation, *h0.orientation))
                return fail(Errc::unsupported, "mixed ImageOrientationPatient in one series (" + h0.file + ", " + h.file + ")");
        }

        // Pixel plans (one per file; each image is then rescaled with its own values).
        bool rescale_varies = false;
        for (const SliceHeader& h : headers_) {
            for (std::uint64_t f = 0; f < std::max<std::uint64_t>(h.frame_values.size(), 1); ++f)
                if (values_of(h, f).rescale != h0.rescale) rescale_varies = true;
            auto plan = plan_pixels(h, rescale_, invert_, h.file.empty() ? name_ : h.file);
            if (!plan) return plan.take_error();
            plans_.push_back(*plan);
        }
        if (rescale_varies && rescale_)
            // Different slopes and intercepts share one volume only as float32 (an
            // image without them keeps its stored values: slope 1, intercept 0).
            for (auto& p : plans_)
                if (!p.palette && p.channels == 1 && !p.px.float_bits) {
                    p.apply_rescale = true;
                    p.out = SampleType::f32;
                }

        // Native pixel data must hold what the header declares, before anything is allocated.
        std::uint64_t stored_frame = 0, available = 0;
        bool compressed = false;
        if (!checked_mul(std::uint64_t{h0.px.rows} * h0.px.cols, std::uint64_t{h0.px.samples} * (h0.px.bits_allocated / 8),
                         stored_frame))
            return fail(Errc::limit_exceeded, "image size overflows");
        for (const SliceHeader& h : headers_) {
            if (h.encapsulated && !h.px.float_bits) {
                // Every frame needs at least one fragment of its own (a lone frame may span several).
                if (h.frames > 1 && h.frames > h.fragments)
                    return make_error(Errc::corrupt, h.file.empty() ? name_ : h.file, std::nullopt,
                                      "NumberOfFrames is " + std::to_string(h.frames) + " but the pixel data holds " +
                                          std::to_string(h.fragments) + " fragment(s)");
                compressed = true;
                continue;
            }
            std::uint64_t need = 0;
            if (!checked_mul(stored_frame, h.frames, need)) return fail(Errc::limit_exceeded, "image size overflows");
            if (h.pixel_bytes < need)
                return make_error(Errc::corrupt, h.file.empty() ? name_ : h.file, std::nullopt,
                                  "pixel data is " + std::to_string(h.pixel_bytes) + " bytes, the header needs " +
                                      std::to_string(need) + " (" + std::to_string(h.frames) + " frame(s) of " +
                                      std::to_string(h0.px.cols) + "x" + std::to_string(h0.px.rows) + "x" +
                                      std::to_string(h0.px.samples) + " at " + std::to_string(h0.px.bits_allocated) +
                                      " bits)");
            // (A deflated file holds less than it decodes to; its values were read in full.)
            if (source_bytes && h.pixel_bytes > source_bytes && compression_of(h) != "deflate")
                return make_error(Errc::corrupt, name_, std::nullopt,
                                  "pixel data length " + std::to_string(h.pixel_bytes) + " runs past the end of the " +
                                      std::to_string(source_bytes) + "-byte file");
            available += need;
        }
        GeometryInput gi;
        gi.rows = h0.px.rows;
        gi.cols = h0.px.cols;
        gi.allow_irregular = allow_irregular_;
        if (h0.orientation) {
            gi.orientation = *h0.orientation;
            gi.has_orientation = true;
        }
        if (h0.pixel_spacing) gi.pixel_spacing = {(*h0.pixel_spacing)[1], (*h0.pixel_spacing)[0]};
        gi.lone_spacing = h0.spacing_between_slices ? h0.spacing_between_slices : h0.slice_thickness;
        if (gi.lone_spacing && !(*gi.lone_spacing > 0)) gi.lone_spacing.reset();
        std::uint64_t images = 0;
        for (std::size_t s = 0; s < headers_.size(); ++s) {
            const SliceHeader& h = headers_[s];
            if (!checked_add(images, h.frames, images) || images > limits.max_axis * limits.max_frames)
                return fail(Errc::limit_exceeded, "too many images");
            const std::array<double, 3> normal{gi.orientation[1] * gi.orientation[5] - gi.orientation[2] * gi.orientation[4],
                                               gi.orientation[2] * gi.orientation[3] - gi.orientation[0] * gi.orientation[5],
                                               gi.orientation[0] * gi.orientation[4] - gi.orientation[1] * gi.orientation[3]};
            for (std::uint64_t f = 0; f < h.frames; ++f) {
                Place p;
                p.source = s;
                p.frame = f;
                p.values = &values_of(h, f);
                if (!h.frame_positions.empty()) p.position = h.frame_positions[f];
                else if (!h.grid_frame_offsets.empty() && h.position)
                    p.position = std::array<double, 3>{(*h.position)[0] + h.grid_frame_offsets[f] * normal[0],
                                                       (*h.position)[1] + h.grid_frame_offsets[f] * normal[1],
                                                       (*h.position)[2] + h.grid_frame_offsets[f] * normal[2]};
                else if (h.frames == 1) p.position = h.position;
                gi.places.push_back(p);
            }
        }
        gi.keep_stored_order = headers_.size() == 1;
        if (gi.keep_stored_order && h0.frames > 1 && h0.frame_positions.empty() && h0.grid_frame_offsets.empty() &&
            h0.position) {
            // A multi-frame file with one position for all frames: stacked from there.
            for (auto& p : gi.places) p.position.reset();
            gi.places.front().position = h0.position;
        }
        auto g = assemble(std::move(gi), name_);
        if (!g) return g.take_error();
        geometry_ = std::move(*g);

        // What the volume records comes from its first image, which the headers
        // choose, never the first file name.
        const SliceHeader& first = headers_[geometry_.order.front().source];
        const ImageValues& v0 = *geometry_.order.front().values;
        Spec& sp = spec_;
        sp = Spec{};
        sp.dims = {h0.px.cols, h0.px.rows, geometry_.depth};
        sp.frames = geometry_.time_points;
        sp.type = plans_[0].out;
        sp.set_channels(plans_[0].channels);
        sp.reset_ranges();
        if (!h0.px.float_bits && !plans_[0].palette && !plans_[0].apply_rescale) {
            const double top = std::ldexp(1.0, static_cast<int>(h0.px.bits_stored));
            for (auto& ch : sp.channels)
                ch.range = h0.px.is_signed ? Range{-top / 2, top / 2 - 1} : Range{0, top - 1};
        }
        sp.spacing = geometry_.spacing;
        sp.position = geometry_.centre;
        sp.orientation = geometry_.orientation;
        sp.frame = geometry_.patient ? Frame::lps : Frame::none;
        if (v0.rescale && !rescale_) sp.rescale = Rescale{v0.rescale->first, v0.rescale->second};
        if (v0.window) sp.window = Window{v0.window->first, v0.window->second};
        sp.compression = compression_of(first);
        sp.metadata = first.metadata;
        sp.metadata.emplace_back("dicom.TransferSyntaxUID", first.transfer_syntax_uid);
        sp.metadata.emplace_back("dicom.TransferSyntax", first.transfer_syntax_name);
        sp.metadata.emplace_back("dicom.images", std::to_string(images));
        sp.metadata.emplace_back("dicom.first_position", num(geometry_.first_position[0]) + " " +
                                                             num(geometry_.first_position[1]) + " " +
                                                             num(geometry_.first_position[2]));
        for (auto& kv : geometry_.metadata) sp.metadata.push_back(kv);
        for (auto& f : geometry_.findings) note(f.code, std::nullopt, f.message);
        const std::string between = headers_.size() == 1 ? "frames" : "images";
        if (rescale_varies) {
            const std::string list = per_image([](const ImageValues& v) {
                return v.rescale ? "slope " + num(v.rescale->first) + " intercept " + num(v.rescale->second)
                                 : std::string("none");
            });
            note("rescale-varies", std::nullopt,
                 "RescaleSlope/Intercept differ between " + between + " (" + list + "): " +
                     (rescale_ ? "each applied to its own image (float32)"
                               : "the first is recorded; --rescale applies each"));
        }
        for (const SliceHeader& h : headers_)
            if (std::string why = lossy_reason(h); !why.empty()) {
                note("lossy", std::nullopt,
                     "lossy compression (" + why + "): the voxels are the decoder's approximation of the original");
                break;
            }
        const std::string windows = per_image([](const ImageValues& v) {
            return v.window ? "centre " + num(v.window->first) + " width " + num(v.window->second) : std::string("none");
        });
        // Windows that differ from slice to slice are the scanner's automatic ones;
        // windows that differ between time points (image kinds) are worth a note.
        if (windows.starts_with("time point "))
            note("window-varies", std::nullopt,
                 "WindowCenter/Width differ between " + between + " (" + windows + "): the first is recorded");
        if (v0.real_world)
            sp.metadata.emplace_back("dicom.RealWorldValueMapping",
                                     "slope " + num(v0.real_world->slope) + " intercept " +
                                         num(v0.real_world->intercept) +
                                         (v0.real_world->units.empty() ? "" : " units " + v0.real_world->units));
        const std::string real = per_image([](const ImageValues& v) {
            return v.real_world ? "slope " + num(v.real_world->slope) + " intercept " + num(v.real_world->intercept) +
                                      (v.real_world->units.empty() ? "" : " " + v.real_world->units)
                                : std::string("none");
        });
        if (real.find(": ") != std::string::npos)
            note("real-world-varies", std::nullopt,
                 "RealWorldValueMapping differs between " + between + " (" + real +
                     "): the first is recorded in dicom.RealWorldValueMapping, never applied");
        if (h0.px.photometric == Photometric::mono1 && !invert_)
            note("monochrome1", std::nullopt, "MONOCHROME1: higher values are darker (--invert-monochrome1 inverts)");

        Evidence ev;
        ev.compressed = compressed;
        // In output samples: what the stored data expands to (colour lookup, rescale to float).
        const double expand = static_cast<double>(sp.bytes_per_voxel()) /
                              static_cast<double>(std::max<std::uint64_t>(1, std::uint64_t{h0.px.samples} * (h0.px.bits_allocated / 8)));
        ev.available_bytes = compressed ? std::max<std::uint64_t>(source_bytes, 1)
                                        : static_cast<std::uint64_t>(static_cast<double>(available) * expand);
        if (compressed && !source_bytes) ev.available_bytes = std::uint64_t{1} << 62;  // series: files checked when read
        VOLIO_TRY(check_spec(sp, limits, ev, name_));
        if (images != sp.dims[2] * sp.frames)
            return make_error(Errc::internal, name_, std::nullopt, "image count does not match the geometry");
        return sp;
    }

    // One value of each image, in the volume's order: "the value" when all agree,
    // else "time point 1: A; time point 2: B" when each time point agrees within
    // itself, else runs of images ("images 1-30: A; images 31-60: B"), 8 at most.
    template <class F>
    std::string per_image(F value) const {
        const auto& order = geometry_.order;
        std::vector<std::string> v;
        v.reserve(order.size());
        for (const Place& p : order) v.push_back(value(*p.values));
        if (std::all_of(v.begin(), v.end(), [&](const std::string& x) { return x == v.front(); })) return v.front();
        const std::uint64_t depth = geometry_.depth;
        bool per_time_point = geometry_.time_points > 1;
        for (std::size_t i = 0; i < v.size() && per_time_point; ++i)
            if (v[i] != v[i - i % depth]) per_time_point = false;
        std::vector<std::string> items;
        if (per_time_point) {
            for (std::uint64_t t = 0; t < geometry_.time_points; ++t)
                items.push_back("time point " + std::to_string(t + 1) + ": " + v[t * depth]);
        } else {
            for (std::size_t i = 0; i < v.size();) {
                std::size_t j = i;
                while (j + 1 < v.size() && v[j + 1] == v[i]) ++j;
                items.push_back((i == j ? "image " + std::to_string(i + 1)
                                        : "images " + std::to_string(i + 1) + "-" + std::to_string(j + 1)) +
                                ": " + v[i]);
                i = j + 1;
            }
        }
        std::string out;
        for (std::size_t i = 0; i < items.size() && i < 8; ++i) out += (i ? "; " : "") + items[i];
        if (items.size() > 8) out += "; ... (" + std::to_string(items.size()) + " in all)";
        return out;
    }

    std::string name_, series_;
    std::size_t files_named_ = 0;  // open_files(): how many
    bool allow_irregular_ = false, rescale_ = false, invert_ = false, show_phi_ = false;
    std::vector<std::byte> bytes_;
    Loaded single_;
    std::vector<SliceHeader> headers_;
    std::vector<PixelPlan> plans_;
    Geometry geometry_;
    std::vector<Finding> skipped_;
    std::vector<SeriesEntry> unchosen_;  // the series, when several and none was picked
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<DicomReader>(); }

}  // namespace volio::dicom
