// Where a NIfTI's header and data are: one file (.nii, .nii.gz) or a pair
// (.hdr + .img, .hdr.gz + .img.gz), and whether a stream is gzipped.
#pragma once

#include <span>
#include <string>

namespace volio::nifti {

// "x.hdr", "x.img", "x.hdr.gz", "x.img.gz" -> "x" with `gz` set; else empty.
inline std::string pair_stem(const std::string& path, bool& gz) {
    auto lower_end = [&](const char* suffix) {
        const std::string s = suffix;
        if (path.size() <= s.size()) return false;
        for (std::size_t i = 0; i < s.size(); ++i) {
            char c = path[path.size() - s.size() + i];
            if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
            if (c != s[i]) return false;
        }
        return true;
    };
    for (const char* s : {".hdr.gz", ".img.gz", ".hdr", ".img"})
        if (lower_end(s)) {
            gz = std::string(s).size() > 4;
            return path.substr(0, path.size() - std::string(s).size());
        }
    return {};
}

inline bool gzip_magic(std::span<const std::byte> head) {
    return head.size() >= 2 && head[0] == std::byte{0x1f} && head[1] == std::byte{0x8b};
}

}  // namespace volio::nifti
