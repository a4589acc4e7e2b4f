// Folders and DICOMDIRs: every DICOM image found is read up to its pixel data
// (which stays on disk) and grouped by SeriesInstanceUID.
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

#include "dcmtk/config/osconfig.h"
#include "dcmtk/dcmdata/dcdeftag.h"
#include "dcmtk/dcmdata/dcfilefo.h"
#include "dcmtk/dcmdata/dcitem.h"
#include "dcmtk/dcmdata/dcsequen.h"

#include "formats/dicom/dicom.h"

namespace volio::dicom {

namespace fs = std::filesystem;

namespace {

// More files than this in one input is a mistake (a whole archive), not a series.
constexpr std::size_t kMaxFiles = 100000;

bool has_dicm_magic(const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return false;
    char b[132];
    const bool ok = std::fread(b, 1, sizeof b, f) == sizeof b && std::equal(b + 128, b + 132, "DICM");
    std::fclose(f);
    return ok;
}

}  // namespace

Result<std::vector<SeriesEntry>> scan_files(const std::vector<std::string>& files, const Limits&, bool show_phi,
                                            std::vector<Finding>& skipped, bool strict) {
    if (files.size() > kMaxFiles)
        return make_error(Errc::limit_exceeded, files.front(), std::nullopt,
                          std::to_string(files.size()) + " files, over the limit of " + std::to_string(kMaxFiles));
    std::vector<std::optional<SliceHeader>> headers(files.size());
    std::vector<std::string> why(files.size());
    (void)parallel_for(files.size(), [&](std::size_t i) -> Status {
        auto l = load_path(files[i]);
        if (!l) {
            why[i] = l.error().message;
            return Status::success();
        }
        auto h = read_header(*l->dataset(), files[i], show_phi);
        if (!h) why[i] = h.error().message;
        else if (h->is_dicomdir) why[i] = "a DICOMDIR";
        else {
            // Found now, while the file is open anyway: the read then needs no second parse.
            locate_native_pixels(*l->dataset(), *h);
            headers[i] = std::move(*h);
        }
        return Status::success();
    });
    std::vector<SeriesEntry> out;
    std::map<std::string, std::size_t> by_uid;
    // An image is one SOP instance wherever its file lies: the same
    // SOPInstanceUID in a second file (a series copied twice into one folder,
    // an export beside its source) is that image again, read once.
    std::map<std::string, std::string> by_instance;  // SOPInstanceUID -> the file read for it
    std::size_t bad = 0, repeated = 0;
    std::string first_bad, first_repeat;
    for (std::size_t i = 0; i < files.size(); ++i) {
        if (!headers[i] && strict)
            return make_error(Errc::corrupt, files[i], std::nullopt, "not a DICOM image: " + why[i]);
        if (!headers[i]) {
            if (why[i] == "a DICOMDIR") continue;
            if (!bad++) first_bad = files[i] + ": " + why[i];
            continue;
        }
        if (const std::string& sop = headers[i]->values.keys.uid; !sop.empty()) {
            auto [at, first] = by_instance.try_emplace(sop, files[i]);
            if (!first) {
                if (!repeated++) first_repeat = files[i] + " repeats " + at->second;
                continue;
            }
        }
        auto [it, fresh] = by_uid.try_emplace(headers[i]->series_uid, out.size());
        if (fresh) out.push_back({headers[i]->series_uid, {}});
        out[it->second].slices.push_back(std::move(*headers[i]));
    }
    if (repeated)
        skipped.push_back({"duplicate-files", std::to_string(repeated) +
                                                  " file(s) repeat the SOPInstanceUID of another and are skipped (first: " +
                                                  first_repeat + ")"});
    if (bad)
        skipped.push_back({"skipped-files", std::to_string(bad) + " file(s) skipped as not readable DICOM images (first: " +
                                                first_bad + ")"});
    return out;
}

Result<std::vector<SeriesEntry>> scan_folder(const std::string& folder, const Limits& limits, bool show_phi,
                                             std::vector<Finding>& skipped) {
    std::vector<std::string> files;
    std::size_t other = 0;
    std::error_code ec;
    // Links are not followed: a series folder cannot reach files outside itself.
    fs::recursive_directory_iterator it(folder, fs::directory_options::skip_permission_denied, ec), end;
    if (ec) return make_error(Errc::cannot_open, folder, std::nullopt, "cannot list the folder: " + ec.message());
    for (; it != end; it.increment(ec)) {
        if (ec) return make_error(Errc::cannot_open, folder, std::nullopt, "cannot list the folder: " + ec.message());
        if (it.depth() > 8) {
            it.disable_recursion_pending();
            continue;
        }
        const fs::directory_entry& e = *it;
        if (e.is_symlink(ec) || !e.is_regular_file(ec)) continue;
        const std::string p = e.path().string();
        if (e.path().filename() == "DICOMDIR") continue;
        if (has_dicm_magic(p)) files.push_back(p);
        else ++other;
        if (files.size() > kMaxFiles)
            return make_error(Errc::limit_exceeded, folder, std::nullopt,
                              "more than " + std::to_string(kMaxFiles) + " DICOM files under the folder");
    }
    std::sort(files.begin(), files.end());
    if (files.empty())
        return make_error(Errc::unknown_format, folder, std::nullopt, "no DICOM file (with the DICM preamble) in the folder");
    if (other) skipped.push_back({"other-files", std::to_string(other) + " file(s) without the DICM preamble ignored"});
    return scan_files(files, limits, show_phi, skipped, /*strict=*/false);
}

Result<std::vector<std::string>> dicomdir_files(DcmDataset& ds, const std::string& dicomdir_path) {
    if (dicomdir_path.empty())
        return make_error(Errc::unsupported, "<memory>", std::nullopt,
                          "a DICOMDIR read from memory cannot reach the files it lists");
    const fs::path base = fs::path(dicomdir_path).parent_path();
    std::error_code ec;
    const fs::path root = fs::weakly_canonical(base.empty() ? fs::path(".") : base, ec);
    DcmSequenceOfItems* seq = nullptr;
    if (ds.findAndGetSequence(DCM_DirectoryRecordSequence, seq).bad() || !seq)
        return make_error(Errc::corrupt, dicomdir_path, std::nullopt, "DICOMDIR without a DirectoryRecordSequence");
    std::vector<std::string> files;
    for (unsigned long i = 0; i < seq->card(); ++i) {
        DcmItem* rec = seq->getItem(i);
        OFString id;
        if (!rec || rec->findAndGetOFStringArray(DCM_ReferencedFileID, id).bad() || id.empty()) continue;
        // Components are separated by backslashes; each must be a plain name.
        fs::path rel;
        std::string comp;
        std::string s = id.c_str();
        s += '\\';
        for (char ch : s) {
            if (ch != '\\') {
                comp += ch;
                continue;
            }
            while (!comp.empty() && comp.back() == ' ') comp.pop_back();
            if (comp.empty() || comp == "." || comp == ".." || comp.find('/') != std::string::npos)
                return make_error(Errc::corrupt, dicomdir_path, std::nullopt,
                                  "DICOMDIR names a file outside its folder: '" + std::string(id.c_str()) + "'");
            rel /= comp;
            comp.clear();
        }
        const fs::path full = fs::weakly_canonical(base / rel, ec);
        const auto [r, f] = std::mismatch(root.begin(), root.end(), full.begin(), full.end());
        if (ec || r != root.end())
            return make_error(Errc::corrupt, dicomdir_path, std::nullopt,
                              "DICOMDIR entry '" + std::string(id.c_str()) + "' leads outside its folder");
        files.push_back((base / rel).string());
        if (files.size() > kMaxFiles)
            return make_error(Errc::limit_exceeded, dicomdir_path, std::nullopt,
                              "DICOMDIR lists more than " + std::to_string(kMaxFiles) + " files");
    }
    if (files.empty()) return make_error(Errc::corrupt, dicomdir_path, std::nullopt, "DICOMDIR lists no image file");
    return files;
}

std::string series_list(const std::vector<SeriesEntry>& series) {
    std::string s;
    for (std::size_t i = 0; i < series.size(); ++i) {
        const SliceHeader& h = series[i].slices.front();
        std::size_t images = 0;
        for (const auto& sl : series[i].slices) images += sl.frames;
        s += i ? "; " : " ";
        s += '#';
        s += std::to_string(i + 1) + ": " + (series[i].uid.empty() ? "(no SeriesInstanceUID)" : series[i].uid) +
             "  " + (h.modality.empty() ? "?" : h.modality) + "  " + std::to_string(h.px.cols) + "x" +
             std::to_string(h.px.rows) + "  " + std::to_string(images) + " image(s)";
        if (!h.series_number.empty()) s += "  SeriesNumber " + h.series_number;
        if (!h.description.empty()) s += "  \"" + h.description + "\"";
    }
    return s;
}

namespace {

// An integer string (DICOM IS: "5", " +5 ", "005"); nullopt when it is none.
std::optional<std::int64_t> integer_text(std::string_view t) {
    while (!t.empty() && t.front() == ' ') t.remove_prefix(1);
    while (!t.empty() && t.back() == ' ') t.remove_suffix(1);
    bool negative = false;
    if (!t.empty() && (t.front() == '+' || t.front() == '-')) {
        negative = t.front() == '-';
        t.remove_prefix(1);
    }
    if (t.empty() || t.size() > 18) return std::nullopt;
    std::int64_t v = 0;
    for (char c : t) {
        if (c < '0' || c > '9') return std::nullopt;
        v = v * 10 + (c - '0');
    }
    return negative ? -v : v;
}

}  // namespace

std::optional<std::int64_t> series_number(const SeriesEntry& series) {
    if (series.slices.empty()) return std::nullopt;
    return integer_text(series.slices.front().series_number);
}

Result<std::size_t> pick_series(const std::vector<SeriesEntry>& series, const std::string& value,
                                const std::string& name) {
    auto refuse = [&](std::string why) {
        return make_error(Errc::usage, name, std::nullopt, why + "; the input holds:" + series_list(series));
    };
    if (value.starts_with('#')) {
        // The place in the list, as `volio info` and the lists here number it.
        const auto k = integer_text(std::string_view(value).substr(1));
        if (!k || value[1] == ' ' || value[1] == '+' || *k < 1 || static_cast<std::uint64_t>(*k) > series.size())
            return refuse("--series '" + value + "': a place in the list is #1 to #" + std::to_string(series.size()));
        return static_cast<std::size_t>(*k - 1);
    }
    for (std::size_t i = 0; i < series.size(); ++i)
        if (series[i].uid == value) return i;
    const auto n = integer_text(value);
    if (!n)
        return refuse("no series '" + value +
                      "' (--series takes a SeriesNumber, a SeriesInstanceUID, or '#K' for the K-th in the list)");
    std::vector<std::size_t> hits;
    for (std::size_t i = 0; i < series.size(); ++i)
        if (series_number(series[i]) == n) hits.push_back(i);
    if (hits.size() == 1) return hits.front();
    if (hits.empty()) {
        std::string why = "no series has SeriesNumber " + std::to_string(*n);
        if (*n >= 1 && static_cast<std::uint64_t>(*n) <= series.size())
            why += " (for #" + std::to_string(*n) + " in the list: --series '#" + std::to_string(*n) + "')";
        return refuse(why);
    }
    std::string which;
    for (std::size_t i : hits) which += (which.empty() ? "#" : ", #") + std::to_string(i + 1);
    return refuse("SeriesNumber " + std::to_string(*n) + " is shared by " + std::to_string(hits.size()) +
                  " series (" + which + "); pick one with --series '#K' (its place in the list) or --series UID");
}

}  // namespace volio::dicom
