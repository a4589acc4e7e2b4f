// TIFF numbered series: a folder or printf pattern of TIFF files (or, with
// series-of, a named member's siblings) is one volume, one file per slice, as
// PNM and image-stack series are (io/numbered_series.h). Each file is read by
// the one-file reader and must hold exactly one page (one slice, one time
// step) of the first file's layout. A single file goes to the one-file reader
// as it is. spec/TIFF.md "Numbered series".
#include <memory>
#include <string>
#include <vector>

#include "formats/tiff/tiff.h"
#include "io/numbered_series.h"

namespace volio::tiff {

namespace {

// "64x64, 1 channel uint8": for messages about differing slices.
std::string describe(const Spec& s) {
    return std::to_string(s.dims[0]) + "x" + std::to_string(s.dims[1]) + ", " +
           std::to_string(s.channel_count()) + (s.channel_count() == 1 ? " channel " : " channels ") +
           std::string(sample_type_name(s.type));
}

bool same_layout(const Spec& a, const Spec& b) {
    return a.dims[0] == b.dims[0] && a.dims[1] == b.dims[1] && a.type == b.type &&
           a.channel_count() == b.channel_count();
}

class TiffSeriesReader final : public Reader {
public:
    Status configure(const FormatOptions& options) override {
        options_ = options;
        return series::series_of_option(options, series_of_);
    }

    Result<Spec> open(const Source& src, const Limits& limits) override {
        files_.clear();
        if (series_of_ && !src.path().empty()) {
            auto s = series::from_member(src.path(), limits.max_axis);
            if (!s) return s.take_error();
            if (s->files.size() > 1) {
                note("series-from-member", std::nullopt,
                     "read " + std::to_string(s->files.size()) + " slices, " + s->how + " (--series-of)");
                return open_series(*s, limits);
            }
        }
        one_ = make_file_reader();
        VOLIO_TRY(one_->configure(options_));
        auto spec = one_->open(src, limits);
        taken_ = take_notes(*one_, 0, "");
        if (!spec) return spec.take_error();
        spec_ = *spec;
        return spec;
    }

    Result<Spec> open_path(const std::string& path, const Limits& limits) override {
        files_.clear();
        auto s = series::from_pattern_or_folder(path, takes_extension, limits.max_axis);
        if (!s) return s.take_error();
        return open_series(*s, limits);
    }

    Status read_frame(std::uint64_t frame, std::span<std::byte> out) override {
        return read_slices(frame, 0, spec_.dims[2], out);
    }

    // A file per slice, or one file's pages.
    bool random_access_slices(std::uint64_t frame) const override {
        return !(one_ && files_.empty()) || one_->random_access_slices(frame);
    }

    Status read_slices(std::uint64_t frame, std::uint64_t z0, std::uint64_t z1,
                       std::span<std::byte> out) override {
        if (one_ && files_.empty()) {
            Status st = one_->read_slices(frame, z0, z1, out);
            taken_ = take_notes(*one_, taken_, "");
            return st;
        }
        const std::uint64_t slice = spec_.bytes_per_slice();
        if (files_.empty() || frame != 0 || z0 > z1 || z1 > files_.size() || out.size() != (z1 - z0) * slice)
            return make_error(Errc::internal, "", std::nullopt, "TIFF series: bad frame, slice range or buffer size");
        for (std::uint64_t z = z0; z < z1; ++z) {
            // One file open at a time: a series may have thousands.
            auto f = open_file(files_[z]);
            if (!f) return f.take_error();
            auto r = make_file_reader();
            VOLIO_TRY(r->configure(options_));
            auto s = r->open(**f, limits_);
            if (!s) return s.take_error();
            const std::size_t seen = r->notes().size();  // open() said them in open_series
            if (!same_layout(*s, spec_) || s->dims[2] != 1 || s->frames != 1)
                return make_error(Errc::corrupt, files_[z], std::nullopt,
                                  "changed since it was opened: now " + describe(*s) + ", was " + describe(spec_));
            Status st = r->read_slices(0, 0, 1, out.subspan((z - z0) * slice, slice));
            take_notes(*r, seen, files_[z]);
            if (!st) return st;
        }
        return Status::success();
    }

private:
    // The notes of `r` from index `from` as this reader's (in a series each
    // names its file); returns how many `r` has.
    std::size_t take_notes(const Reader& r, std::size_t from, const std::string& file) {
        const auto& ns = r.notes();
        for (std::size_t i = from; i < ns.size(); ++i)
            note(ns[i].code, ns[i].offset, file.empty() ? ns[i].message : file + ": " + ns[i].message);
        return ns.size();
    }

    Result<Spec> open_series(const series::Series& set, const Limits& limits) {
        limits_ = limits;
        Spec first;
        std::uint64_t available = 0;
        for (std::size_t i = 0; i < set.files.size(); ++i) {
            const std::string& file = set.files[i];
            auto f = open_file(file);
            if (!f) return f.take_error();
            auto r = make_file_reader();
            VOLIO_TRY(r->configure(options_));
            auto s = r->open(**f, limits);
            take_notes(*r, 0, file);
            if (!s) return s.take_error();
            // A series is one page per file; a stack inside one is not guessed at.
            if (s->dims[2] != 1 || s->frames != 1)
                return make_error(Errc::unsupported, file, std::nullopt,
                                  "holds " + std::to_string(s->dims[2] * s->frames) + " pages (" +
                                      std::to_string(s->dims[2]) + " slices x " + std::to_string(s->frames) +
                                      " time steps); " + set.how +
                                      " takes one page per file (read a multi-page TIFF by naming it alone)");
            if (i == 0) {
                first = *s;
            } else if (!same_layout(*s, first)) {
                return make_error(Errc::corrupt, file, std::nullopt,
                                  "slice " + std::to_string(i) + " is " + describe(*s) + ", the series' first slice '" +
                                      set.files.front() + "' is " + describe(first) + " (slices must match)");
            }
            available += (*f)->size();
            files_.push_back(file);
        }
        Spec s = first;
        s.dims[2] = files_.size();
        s.metadata.emplace_back("series.first", files_.front());
        s.metadata.emplace_back("series.count", std::to_string(files_.size()));
        VOLIO_TRY(check_spec(s, limits, Evidence{available, s.compression != "none", 0}, files_.front()));
        spec_ = s;
        return s;
    }

    FormatOptions options_;
    bool series_of_ = false;
    std::unique_ptr<Reader> one_;     // a single file
    std::vector<std::string> files_;  // a series, in slice order
    Limits limits_;
    std::size_t taken_ = 0;           // notes of one_ already taken
};

}  // namespace

std::unique_ptr<Reader> make_reader() { return std::make_unique<TiffSeriesReader>(); }

}  // namespace volio::tiff
