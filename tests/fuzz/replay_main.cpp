// Replays files through LLVMFuzzerTestOneInput without libFuzzer (any
// compiler): `fuzz_replay PATH...`, each PATH a file or a folder (searched
// recursively, in sorted order). A crash or sanitizer report is the failure;
// a missing PATH is reported and skipped (samples/ may not exist yet).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace fs = std::filesystem;

namespace {

int replay(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "fuzz_replay: cannot read %s\n", p.c_str());
        return 1;
    }
    std::vector<char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stderr, "fuzz_replay: %s (%zu bytes)\n", p.c_str(), buf.size());
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(buf.data()), buf.size());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: fuzz_replay FILE_OR_FOLDER...\n");
        return 2;
    }
    std::size_t count = 0;
    int failures = 0;
    for (int i = 1; i < argc; ++i) {
        const fs::path arg(argv[i]);
        std::error_code ec;
        if (fs::is_directory(arg, ec)) {
            std::vector<fs::path> files;
            for (auto it = fs::recursive_directory_iterator(arg, ec); !ec && it != fs::end(it);
                 it.increment(ec))
                if (it->is_regular_file(ec)) files.push_back(it->path());
            std::sort(files.begin(), files.end());
            for (const auto& f : files) {
                failures += replay(f);
                ++count;
            }
        } else if (fs::is_regular_file(arg, ec)) {
            failures += replay(arg);
            ++count;
        } else {
            std::fprintf(stderr, "fuzz_replay: %s does not exist, skipped\n", argv[i]);
        }
    }
    std::fprintf(stderr, "fuzz_replay: %zu inputs replayed, %d unreadable\n", count, failures);
    return failures ? 1 : 0;
}
