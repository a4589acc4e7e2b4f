// Several files written as one (a header and its data: a detached Nrrd, a
// NIfTI pair, a MetaImage .mhd), committed all or nothing as far as renames
// allow: in the order given (the data first, so a header never names missing
// data); when one fails, those already committed are removed (their real
// targets: a name given through a symbolic link keeps its link).
#pragma once

#include <cstdio>
#include <initializer_list>

#include "io/atomic_file.h"

namespace volio {

inline Status commit_files(std::initializer_list<AtomicFile*> files) {
    std::size_t done = 0;
    for (AtomicFile* f : files) {
        if (Status st = f->commit(); !st) {
            for (AtomicFile* g : files) {
                if (done-- == 0) break;
                std::remove(g->target().c_str());
            }
            return st;
        }
        ++done;
    }
    return Status::success();
}

}  // namespace volio
