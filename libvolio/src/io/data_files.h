// Data files named by a text header (a detached Nrrd's `data file`, a NIfTI
// .hdr's .img, a MetaImage's ElementDataFile), resolved safely: against the
// header's folder only. Absolute names, "..", and links that lead out of the
// folder are refused unless the reader option allow-external-data is set;
// anything that is not a regular file (devices, FIFOs, folders) is always
// refused, so a header can never make volio read /dev/zero forever or block on
// a pipe.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "volio/source.h"

namespace volio {

// Longest data file name accepted (longer ones are refused before any lookup).
constexpr std::size_t kMaxDataFileNameLength = 1024;

struct DataFile {
    std::string path;        // the header's folder joined with the name
    std::uint64_t size = 0;  // bytes, when resolved
};

// `names` as written in the header of `header_src`; `format` names the format in
// messages ("Nrrd data file 'x' is an absolute path ...").
Result<std::vector<DataFile>> resolve_data_files(const std::vector<std::string>& names, const Source& header_src,
                                                 bool allow_external, const std::string& format);

// The one data file a reader keeps open: reopened when another is asked for,
// refused when its size is no longer the one resolved from the header.
class OpenDataFile {
public:
    explicit OpenDataFile(std::string format) : format_(std::move(format)) {}
    // File `index` of the reader's list, at `path`, of `size` bytes when resolved.
    Result<const Source*> get(std::size_t index, const std::string& path, std::uint64_t size);

private:
    std::string format_;  // "Nrrd", "MetaImage": for messages
    std::unique_ptr<Source> file_;
    std::size_t index_ = 0;
};

}  // namespace volio
