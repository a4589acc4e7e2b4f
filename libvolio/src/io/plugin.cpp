#include "io/plugin.h"

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <system_error>
#include <vector>

#include "io/plugin_entry.h"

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

struct Loaded {
    void* handle = nullptr;
    std::string failure;
};

Loaded load(const std::string& name) {
    const std::string file = "libvolio-" + name + ".so";
    Loaded l;
    std::vector<fs::path> candidates;
    if (const char* dir = std::getenv("VOLIO_PLUGIN_DIR"); dir && *dir) candidates.emplace_back(dir);
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) candidates.push_back(exe.parent_path().parent_path() / VOLIO_PLUGIN_LIBDIR / "volio");
    candidates.emplace_back(VOLIO_PLUGIN_INSTALL_DIR);
    for (const fs::path& dir : candidates) {
        const fs::path p = dir / file;
        if (!fs::exists(p, ec)) continue;
        l.handle = ::dlopen(p.c_str(), RTLD_LAZY | RTLD_LOCAL);
        if (!l.handle) l.failure = "cannot load " + p.string() + ": " + ::dlerror();
        return l;
    }
    l.failure = "the plugin " + file + " is not installed (looked in $VOLIO_PLUGIN_DIR, LIBDIR/volio beside " +
                "the program, " + VOLIO_PLUGIN_INSTALL_DIR + ")";
    return l;
}

const Loaded& loaded(const std::string& name) {
    static std::mutex mutex;
    static std::map<std::string, Loaded> plugins;  // never unloaded: their objects live until exit
    std::lock_guard lock(mutex);
    auto it = plugins.find(name);
    if (it == plugins.end()) it = plugins.emplace(name, load(name)).first;
    return it->second;
}

// A format plugin (not OpenImageIO's C interface) must come from this build.
void* format_symbol(const char* name, const std::string& fn, std::string& why) {
    using IdFn = const char* (*)();
    auto id = reinterpret_cast<IdFn>(symbol(name, "volio_plugin_build_id", why));
    if (!id) return nullptr;
    if (std::strcmp(id(), VOLIO_PLUGIN_BUILD_ID) != 0) {
        why = std::string("libvolio-") + name + ".so is from another build (" + id() + ", this program is " +
              VOLIO_PLUGIN_BUILD_ID + ")";
        return nullptr;
    }
    return symbol(name, fn.c_str(), why);
}

Error unavailable(const char* name, const std::string& why) {
    return make_error(Errc::unsupported, "", std::nullopt, std::string("the ") + name + " format is unavailable: " + why);
}

// Stand-ins when a plugin cannot be used: every call says why.
class UnavailableReader final : public Reader {
public:
    explicit UnavailableReader(Error e) : error_(std::move(e)) {}
    Status configure(const FormatOptions&) override { return Status::success(); }
    Result<Spec> open(const Source& src, const Limits&) override { return fail(src.name()); }
    Result<Spec> open_path(const std::string& path, const Limits&) override { return fail(path); }
    Result<Spec> open_files(const std::vector<std::string>& paths, const Limits&) override {
        return fail(paths.empty() ? std::string() : paths.front());
    }
    Status read_frame(std::uint64_t, std::span<std::byte>) override { return fail(""); }

private:
    Error fail(const std::string& file) const {
        Error e = error_;
        e.file = file;
        return e;
    }
    Error error_;
};

class UnavailableWriter final : public Writer {
public:
    explicit UnavailableWriter(Error e) : error_(std::move(e)) {}
    Status accepts(const Spec&) const override { return error_; }
    Status write(const Volume&, Sink&) override { return error_; }
    Status write_files(const Volume&, const std::string&, bool) override { return error_; }

private:
    Error error_;
};

}  // namespace

void* symbol(const char* name, const char* fn, std::string& why) {
#ifdef VOLIO_FORMATS_LINKED_IN
    // Every plugin is linked into the program (the instrumented fuzz build,
    // whose executables export their symbols): its functions are the program's own.
    if (void* p = ::dlsym(RTLD_DEFAULT, fn)) return p;
    why = std::string("plugin ") + name + ": " + fn + " is not linked into this program";
    return nullptr;
#endif
    // (Not an #else: the loader below stays compiled, and used, in both builds.)
    const Loaded& l = loaded(name);
    if (!l.handle) {
        why = l.failure;
        return nullptr;
    }
    void* f = ::dlsym(l.handle, fn);
    if (!f) why = std::string("libvolio-") + name + ".so has no " + fn + " (an older plugin?)";
    return f;
}

std::unique_ptr<Reader> make_reader(const char* name) {
    std::string why;
    using Make = Reader* (*)();
    if (auto make = reinterpret_cast<Make>(format_symbol(name, std::string("volio_") + name + "_make_reader", why)))
        return std::unique_ptr<Reader>(make());
    return std::make_unique<UnavailableReader>(unavailable(name, why));
}

std::unique_ptr<Writer> make_writer(const char* name) {
    std::string why;
    using Make = Writer* (*)();
    if (auto make = reinterpret_cast<Make>(format_symbol(name, std::string("volio_") + name + "_make_writer", why)))
        return std::unique_ptr<Writer>(make());
    return std::make_unique<UnavailableWriter>(unavailable(name, why));
}

}  // namespace volio::plugin
