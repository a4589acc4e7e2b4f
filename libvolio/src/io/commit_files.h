// Several files written as one (a header and its data: a detached Nrrd, a
// NIfTI pair, a MetaImage .mhd; the slices of a PNM or PNG stack), committed
// all or nothing as far as renames allow (AtomicFile::commit_all): every file
// written, fsynced and given a temporary name first, then renamed in the order
// given (the data first, so a header never names missing data) with SIGINT,
// SIGTERM and SIGHUP held back until the last; when one rename fails, those
// already renamed are removed (their real targets: a name given through a
// symbolic link keeps its link).
#pragma once

#include <initializer_list>
#include <memory>
#include <span>
#include <vector>

#include "io/atomic_file.h"

namespace volio {

inline Status commit_files(std::initializer_list<AtomicFile*> files) {
    return AtomicFile::commit_all(std::span<AtomicFile* const>(files.begin(), files.size()));
}

inline Status commit_files(const std::vector<std::unique_ptr<AtomicFile>>& files) {
    std::vector<AtomicFile*> list;
    list.reserve(files.size());
    for (const auto& f : files) list.push_back(f.get());
    return AtomicFile::commit_all(list);
}

}  // namespace volio
