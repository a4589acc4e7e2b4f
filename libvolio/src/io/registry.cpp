// The format table: one line per format. Each format's descriptor lives in its
// own folder (formats/<name>/<name>_format.cpp).
#include <algorithm>
#include <array>
#include <cctype>

#include "volio/format.h"

namespace volio {

extern const FormatInfo rvf_format;
extern const FormatInfo avf_format;
extern const FormatInfo xvf_format;
extern const FormatInfo raw_format;
extern const FormatInfo tiff_format;
extern const FormatInfo nrrd_format;
extern const FormatInfo dicom_format;
extern const FormatInfo pnm_format;
extern const FormatInfo imagestack_format;
extern const FormatInfo nifti_format;
extern const FormatInfo metaimage_format;

namespace {
const FormatInfo* const kFormats[] = {
    &rvf_format,
    &avf_format,
    &xvf_format,
    &raw_format,
    &dicom_format,  // before TIFF: a DICOM preamble may itself be a TIFF header ("DICM" at 128 decides)
    &tiff_format,
    &nrrd_format,
    &pnm_format,
    &imagestack_format,
    &nifti_format,
    &metaimage_format,
};

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}
}  // namespace

std::span<const FormatInfo* const> formats() { return kFormats; }

const FormatInfo* find_format(std::string_view name) {
    std::string n = lower(name);
    for (const FormatInfo* f : kFormats)
        if (f->name == n) return f;
    return nullptr;
}

// The longest extension that ends the name wins: "x.nii.gz" is NIfTI's "nii.gz".
const FormatInfo* format_for_extension(std::string_view path) {
    auto slash = path.find_last_of('/');
    std::string base = lower(slash == std::string_view::npos ? path : path.substr(slash + 1));
    const FormatInfo* best = nullptr;
    std::size_t best_len = 0;
    for (const FormatInfo* f : kFormats)
        for (auto e : f->extensions)
            if (base.size() > e.size() + 1 && e.size() > best_len && base[base.size() - e.size() - 1] == '.' &&
                base.compare(base.size() - e.size(), e.size(), e) == 0) {
                best = f;
                best_len = e.size();
            }
    return best;
}

}  // namespace volio
