// Writes a volume through the installed library (RVF, or TIFF through the
// installed plugin, by the extension of argv[1]), reads it back, checks the voxels.
#include <cstdio>
#include <cstring>

#include "volio/io.h"

int main(int argc, char** argv) {
    if (argc != 2) return 2;
    volio::Spec s;
    s.dims = {3, 2, 1};
    volio::Volume v = volio::Volume::allocate(s);
    for (int i = 0; i < 6; ++i) v.frames[0].data()[i] = std::byte(i * 40);
    if (auto st = volio::write(v, argv[1]); !st) {
        std::fprintf(stderr, "%s\n", st.error().to_string().c_str());
        return 1;
    }
    auto back = volio::read(argv[1]);
    if (!back) {
        std::fprintf(stderr, "%s\n", back.error().to_string().c_str());
        return 1;
    }
    bool same = std::memcmp(back->frames[0].data(), v.frames[0].data(), 6) == 0;
    std::printf("%s\n", same ? "consumer ok" : "consumer MISMATCH");
    return same ? 0 : 1;
}
