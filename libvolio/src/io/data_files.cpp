// Safe resolution of the data files a header names: see data_files.h.
#include <sys/stat.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>

#include "io/data_files.h"

namespace volio {

namespace {

std::string parent_dir(const std::string& path) {
    auto slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

bool has_dotdot(const std::string& name) {
    std::size_t b = 0;
    while (b <= name.size()) {
        std::size_t e = name.find('/', b);
        if (e == std::string::npos) e = name.size();
        if (name.compare(b, e - b, "..") == 0 && e - b == 2) return true;
        b = e + 1;
    }
    return false;
}

std::optional<std::string> real_path(const std::string& p) {
    char buf[PATH_MAX];
    if (!::realpath(p.c_str(), buf)) return std::nullopt;
    return std::string(buf);
}

}  // namespace

Result<std::vector<DataFile>> resolve_data_files(const std::vector<std::string>& names, const Source& header_src,
                                                 bool allow_external, const std::string& format) {
    std::vector<DataFile> out;
    const std::string header_path = header_src.path();
    const std::string hint = " (the reader option allow-external-data, --allow-external-data, permits it)";
    auto refuse = [&](const std::string& name, std::string why) -> Error {
        return make_error(Errc::unsupported, header_src.name(), std::nullopt,
                          format + " data file '" + name.substr(0, 200) + "' " + why);
    };
    std::optional<std::string> dir_real;
    const std::string dir = header_path.empty() ? std::string() : parent_dir(header_path);
    if (!dir.empty()) dir_real = real_path(dir);
    out.reserve(names.size());
    for (const std::string& name : names) {
        if (name.empty()) return make_error(Errc::corrupt, header_src.name(), std::nullopt, format + " data file name is empty");
        if (name.size() > kMaxDataFileNameLength)
            return make_error(Errc::corrupt, header_src.name(), std::nullopt,
                              format + " data file name of " + std::to_string(name.size()) + " characters (at most " +
                                  std::to_string(kMaxDataFileNameLength) + ")");
        if (name.find('\0') != std::string::npos) return refuse("", "holds a NUL character");
        if (name == "-") return refuse(name, "means standard input, which volio does not read data from");
        const bool absolute = name.front() == '/';
        if (!allow_external) {
            if (absolute) return refuse(name, "is an absolute path, outside the header's folder" + hint);
            if (has_dotdot(name)) return refuse(name, "goes up with '..', outside the header's folder" + hint);
        }
        if (!absolute && header_path.empty())
            return make_error(Errc::cannot_open, header_src.name(), std::nullopt,
                              "a detached " + format + " header read from memory cannot reach its data file '" +
                                  name.substr(0, 200) + "'; open the header by its path");
        const std::string full = absolute ? name : dir + "/" + name;
        struct stat st {};
        if (::stat(full.c_str(), &st) != 0)
            return make_error(Errc::cannot_open, full, std::nullopt,
                              format + " data file: cannot open: " + std::strerror(errno));
        if (!S_ISREG(st.st_mode))
            return refuse(name, S_ISDIR(st.st_mode)    ? std::string("is a folder")
                                : S_ISFIFO(st.st_mode) ? std::string("is a FIFO, not a regular file")
                                                       : std::string("is a device or other special file, not a regular file"));
        if (!allow_external) {
            auto real = real_path(full);
            if (!real || !dir_real)
                return make_error(Errc::cannot_open, full, std::nullopt,
                                  format + " data file: cannot resolve: " + std::strerror(errno));
            const std::string& d = *dir_real;
            const bool inside = real->size() > d.size() && real->compare(0, d.size(), d) == 0 &&
                                ((*real)[d.size()] == '/' || d == "/");
            if (!inside) return refuse(name, "is a link to '" + real->substr(0, 200) + "', outside the header's folder" + hint);
        }
        out.push_back({full, static_cast<std::uint64_t>(st.st_size)});
    }
    return out;
}

Result<const Source*> OpenDataFile::get(std::size_t index, const std::string& path, std::uint64_t size) {
    if (index_ != index || !file_) {
        file_.reset();
        auto f = open_file(path);
        if (!f) return f.take_error();
        if ((*f)->size() != size)
            return (*f)->error(Errc::cannot_open, 0, format_ + " data file changed size since the header was read");
        file_ = std::move(*f);
        index_ = index;
    }
    return file_.get();
}

}  // namespace volio
