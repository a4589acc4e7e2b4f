#include "io/plugin.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>
#include <vector>

// Set by libvolio/CMakeLists.txt; other builds of these sources (the fuzzers)
// find the plugin through $VOLIO_PLUGIN_DIR.
#ifndef VOLIO_PLUGIN_LIBDIR
#define VOLIO_PLUGIN_LIBDIR "lib"
#endif
#ifndef VOLIO_PLUGIN_INSTALL_DIR
#define VOLIO_PLUGIN_INSTALL_DIR "/usr/local/lib/volio"
#endif

namespace volio::plugin {

namespace fs = std::filesystem;

namespace {

constexpr const char* kOiioPlugin = "libvolio-oiio.so";

struct Loaded {
    void* handle = nullptr;
    std::string failure;
};

Loaded load_oiio() {
    Loaded l;
    std::vector<fs::path> candidates;
    if (const char* dir = std::getenv("VOLIO_PLUGIN_DIR"); dir && *dir) candidates.emplace_back(dir);
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back(exe.parent_path().parent_path() / VOLIO_PLUGIN_LIBDIR / "volio");
    candidates.emplace_back(VOLIO_PLUGIN_INSTALL_DIR);
    for (const fs::path& dir : candidates) {
        const fs::path p = dir / kOiioPlugin;
        if (!fs::exists(p, ec)) continue;
        l.handle = ::dlopen(p.c_str(), RTLD_LAZY | RTLD_LOCAL);
        if (!l.handle) l.failure = "cannot load " + p.string() + ": " + ::dlerror();
        return l;
    }
    l.failure = std::string("the OpenImageIO plugin ") + kOiioPlugin +
                " is not installed (looked in $VOLIO_PLUGIN_DIR, LIBDIR/volio beside the program, " +
                VOLIO_PLUGIN_INSTALL_DIR + ")";
    return l;
}

}  // namespace

void* oiio_symbol(const char* symbol, std::string& why) {
    static std::once_flag once;
    static Loaded loaded;
    std::call_once(once, [] { loaded = load_oiio(); });
    if (!loaded.handle) {
        why = loaded.failure;
        return nullptr;
    }
    void* fn = ::dlsym(loaded.handle, symbol);
    if (!fn) why = std::string(kOiioPlugin) + " has no " + symbol + " (an older plugin?)";
    return fn;
}

}  // namespace volio::plugin
