#include "io/numbered_series.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <system_error>

namespace volio::series {

namespace fs = std::filesystem;

namespace {

// Longer digit runs are not numbers to us (they would not fit 64 bits).
constexpr std::size_t kMaxDigits = 18;

struct Entry {
    std::string name;
    NameParts parts;
};

std::string folder_of(const std::string& path) {
    auto slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

std::string base_of(const std::string& path) {
    auto slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string join(const std::string& folder, const std::string& name) {
    if (folder == ".") return name;
    if (!folder.empty() && folder.back() == '/') return folder + name;
    return folder + "/" + name;
}

// The regular files of `folder` (links, sub-folders, devices and hidden files
// are not series members: a link could lead out of the folder).
Result<std::vector<Entry>> list_files(const std::string& folder, std::uint64_t max_entries) {
    std::error_code ec;
    fs::directory_iterator it(folder, ec);
    if (ec) return make_error(Errc::cannot_open, folder, std::nullopt, "cannot list the folder: " + ec.message());
    std::vector<Entry> out;
    std::uint64_t seen = 0;
    for (; it != fs::directory_iterator(); it.increment(ec)) {
        if (ec) return make_error(Errc::cannot_open, folder, std::nullopt, "cannot list the folder: " + ec.message());
        if (++seen > max_entries)
            return make_error(Errc::limit_exceeded, folder, std::nullopt,
                              "the folder holds more than " + std::to_string(max_entries) +
                                  " entries (the limit on slices; raise it with --max-axis)");
        std::string name = it->path().filename().string();
        if (name.empty() || name[0] == '.') continue;
        auto st = it->symlink_status(ec);
        if (ec || !fs::is_regular_file(st)) continue;
        out.push_back({name, split_name(name)});
    }
    return out;
}

std::string padded(std::uint64_t n, std::size_t width) {
    std::string d = std::to_string(n);
    if (d.size() < width) d.insert(0, width - d.size(), '0');
    return d;
}

// Orders the members by number; refuses duplicates and gaps by name.
Result<Series> ordered(std::vector<Entry> members, const std::string& folder, std::string how,
                       std::uint64_t max_files) {
    if (members.size() > max_files)
        return make_error(Errc::limit_exceeded, folder, std::nullopt,
                          how + ": " + std::to_string(members.size()) + " files, more than the " +
                              std::to_string(max_files) + " slices the limits allow (--max-axis)");
    std::sort(members.begin(), members.end(), [](const Entry& a, const Entry& b) {
        return a.parts.number != b.parts.number ? a.parts.number < b.parts.number : a.name < b.name;
    });
    Series s;
    s.how = std::move(how);
    s.first = members.empty() ? 0 : members.front().parts.number;
    for (std::size_t i = 0; i < members.size(); ++i) {
        if (i > 0) {
            const Entry& prev = members[i - 1];
            const Entry& cur = members[i];
            if (cur.parts.number == prev.parts.number)
                return make_error(Errc::corrupt, join(folder, cur.name), std::nullopt,
                                  "'" + prev.name + "' and '" + cur.name + "' have the same number " +
                                      std::to_string(cur.parts.number) + " in " + s.how);
            if (cur.parts.number != prev.parts.number + 1) {
                std::string missing = cur.parts.prefix +
                                      padded(prev.parts.number + 1, prev.parts.digits.size()) +
                                      cur.parts.suffix;
                return make_error(Errc::corrupt, join(folder, missing), std::nullopt,
                                  "missing slice '" + missing + "' between '" + prev.name + "' and '" +
                                      cur.name + "' in " + s.how + " (a gap in the numbering)");
            }
        }
        s.files.push_back(join(folder, members[i].name));
    }
    return s;
}

bool same_series(const NameParts& a, const NameParts& b) {
    return a.has_number && b.has_number && a.prefix == b.prefix && a.suffix == b.suffix;
}

}  // namespace

NameParts split_name(std::string_view name) {
    NameParts p;
    std::size_t end = name.size();
    while (end > 0 && !std::isdigit(static_cast<unsigned char>(name[end - 1]))) --end;
    std::size_t begin = end;
    while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
    if (begin == end || end - begin > kMaxDigits) {
        p.prefix = std::string(name);
        return p;
    }
    p.prefix = std::string(name.substr(0, begin));
    p.digits = std::string(name.substr(begin, end - begin));
    p.suffix = std::string(name.substr(end));
    for (char c : p.digits) p.number = p.number * 10 + static_cast<std::uint64_t>(c - '0');
    p.has_number = true;
    return p;
}

std::string extension_of(std::string_view name) {
    auto slash = name.find_last_of('/');
    if (slash != std::string_view::npos) name = name.substr(slash + 1);
    auto dot = name.find_last_of('.');
    if (dot == std::string_view::npos || dot == 0) return {};
    std::string ext(name.substr(dot + 1));
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

Result<Series> from_member(const std::string& member, std::uint64_t max_files) {
    const std::string folder = folder_of(member);
    const std::string base = base_of(member);
    const NameParts mine = split_name(base);
    if (!mine.has_number) {
        Series s;
        s.files = {member};
        s.how = "the single file '" + base + "'";
        return s;
    }
    auto entries = list_files(folder, std::max<std::uint64_t>(max_files, 1) * 16);
    if (!entries) return entries.take_error();
    std::vector<Entry> members;
    bool found_self = false;
    for (auto& e : *entries) {
        if (!same_series(e.parts, mine)) continue;
        found_self |= e.name == base;
        members.push_back(std::move(e));
    }
    if (!found_self) {  // the member itself is a link or vanished: read just it
        Series s;
        s.files = {member};
        s.how = "the single file '" + base + "'";
        return s;
    }
    return ordered(std::move(members), folder,
                   "the series " + mine.prefix + std::string(mine.digits.size(), '#') + mine.suffix +
                       " found from '" + base + "'",
                   max_files);
}

bool is_pattern(std::string_view path) {
    auto slash = path.find_last_of('/');
    std::string_view base = slash == std::string_view::npos ? path : path.substr(slash + 1);
    return base.find('%') != std::string_view::npos;
}

Result<Pattern> parse_pattern(const std::string& pattern) {
    Pattern pt;
    pt.folder = folder_of(pattern);
    const std::string base = base_of(pattern);
    if (pt.folder.find('%') != std::string::npos)
        return make_error(Errc::usage, pattern, std::nullopt,
                          "a series pattern may hold % only in the file name, not in its folder");
    bool have_conv = false, zero_pad = false;
    for (std::size_t i = 0; i < base.size(); ++i) {
        std::string& lit = have_conv ? pt.suffix : pt.prefix;
        if (base[i] != '%') {
            lit += base[i];
            continue;
        }
        if (i + 1 < base.size() && base[i + 1] == '%') {
            lit += '%';
            ++i;
            continue;
        }
        std::size_t j = i + 1;
        if (j < base.size() && base[j] == '0') { zero_pad = true; ++j; }
        std::size_t digits_begin = j;
        while (j < base.size() && std::isdigit(static_cast<unsigned char>(base[j])) && j - digits_begin < 2)
            pt.width = pt.width * 10 + static_cast<std::size_t>(base[j++] - '0');
        const bool bad_width = pt.width > 0 && !zero_pad;  // "%3d" pads with spaces
        if (have_conv || j >= base.size() || base[j] != 'd' || bad_width)
            return make_error(Errc::usage, pattern, std::nullopt,
                              "a series pattern holds exactly one %d or %0Nd (and %% for a percent "
                              "sign), found '" + base.substr(i, std::min<std::size_t>(j + 1, base.size()) - i) +
                                  "'");
        have_conv = true;
        i = j;
    }
    if (!have_conv)
        return make_error(Errc::usage, pattern, std::nullopt, "a series pattern needs one %d or %0Nd");
    pt.base = base;
    return pt;
}

Result<std::string> slice_path(const std::string& path, std::uint64_t z, std::uint64_t count) {
    if (is_pattern(path)) {
        auto pt = parse_pattern(path);
        if (!pt) return pt.take_error();
        std::string digits = std::to_string(z);
        if (digits.size() < pt->width) digits.insert(0, pt->width - digits.size(), '0');
        return join(pt->folder, pt->prefix + digits + pt->suffix);
    }
    if (count <= 1) return path;
    const std::size_t width = std::to_string(count - 1).size();
    std::string digits = std::to_string(z);
    digits.insert(0, width - digits.size(), '0');
    auto slash = path.find_last_of('/');
    auto dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash) || dot == slash + 1)
        return path + "-" + digits;
    return path.substr(0, dot) + "-" + digits + path.substr(dot);
}

Result<Series> from_pattern(const std::string& pattern, std::uint64_t max_files) {
    auto pt = parse_pattern(pattern);
    if (!pt) return pt.take_error();
    const std::string& folder = pt->folder;
    const std::string& base = pt->base;
    const std::string& prefix = pt->prefix;
    const std::string& suffix = pt->suffix;
    const std::size_t width = pt->width;
    auto entries = list_files(folder, std::max<std::uint64_t>(max_files, 1) * 16);
    if (!entries) return entries.take_error();
    std::vector<Entry> members;
    for (auto& e : *entries) {
        const std::string& n = e.name;
        if (n.size() <= prefix.size() + suffix.size() || n.compare(0, prefix.size(), prefix) != 0 ||
            n.compare(n.size() - suffix.size(), suffix.size(), suffix) != 0)
            continue;
        std::string digits = n.substr(prefix.size(), n.size() - prefix.size() - suffix.size());
        if (digits.size() > kMaxDigits ||
            !std::all_of(digits.begin(), digits.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
            continue;
        // What printf would have written: at least `width` digits, no other leading zeros.
        if (digits.size() < std::max<std::size_t>(width, 1)) continue;
        if (digits.size() > std::max<std::size_t>(width, 1) && digits[0] == '0') continue;
        e.parts = NameParts{prefix, digits, suffix, 0, true};
        for (char c : digits) e.parts.number = e.parts.number * 10 + static_cast<std::uint64_t>(c - '0');
        members.push_back(std::move(e));
    }
    if (members.empty())
        return make_error(Errc::cannot_open, pattern, std::nullopt, "no file matches the pattern");
    return ordered(std::move(members), folder, "the pattern '" + base + "'", max_files);
}

Result<Series> from_folder(const std::string& folder, const ExtensionFilter& accept,
                           std::uint64_t max_files) {
    auto entries = list_files(folder, std::max<std::uint64_t>(max_files, 1) * 16);
    if (!entries) return entries.take_error();
    std::vector<Entry> members;
    for (auto& e : *entries)
        if (accept(extension_of(e.name))) members.push_back(std::move(e));
    if (members.empty())
        return make_error(Errc::cannot_open, folder, std::nullopt, "the folder holds no slice files of this format");
    std::sort(members.begin(), members.end(), [](const Entry& a, const Entry& b) { return a.name < b.name; });
    const std::string how = "the folder '" + folder + "'";
    if (members.size() == 1) {
        Series s;
        s.files = {join(folder, members[0].name)};
        s.first = members[0].parts.number;
        s.how = how;
        return s;
    }
    for (const Entry& e : members)
        if (!e.parts.has_number)
            return make_error(Errc::corrupt, join(folder, e.name), std::nullopt,
                              "cannot place '" + e.name + "' in " + how +
                                  ": slice files need a number in their names");
    for (const Entry& e : members)
        if (!same_series(e.parts, members[0].parts))
            return make_error(Errc::usage, folder, std::nullopt,
                              how + " holds more than one series ('" + members[0].name + "' and '" +
                                  e.name + "'); open one of them by a member or a pattern");
    return ordered(std::move(members), folder, how, max_files);
}

bool folder_has(const std::string& folder, const ExtensionFilter& accept) {
    std::error_code ec;
    fs::directory_iterator it(folder, ec);
    if (ec) return false;
    int looked = 0;
    for (; it != fs::directory_iterator() && looked < 4096; it.increment(ec), ++looked) {
        if (ec) return false;
        std::string name = it->path().filename().string();
        if (!name.empty() && name[0] != '.' && accept(extension_of(name))) return true;
    }
    return false;
}

Result<Series> from_pattern_or_folder(const std::string& path, const ExtensionFilter& accept,
                                      std::uint64_t max_files) {
    return is_pattern(path) ? from_pattern(path, max_files) : from_folder(path, accept, max_files);
}

Status series_of_option(const FormatOptions& options, bool& series_of) {
    for (const auto& [k, v] : options) {
        if (k != "series-of" && k != "single-file") continue;
        bool yes = false;
        if (v == "yes" || v == "1" || v == "true") yes = true;
        else if (v == "no" || v == "0" || v == "false") yes = false;
        else return make_error(Errc::usage, "", std::nullopt, k + " takes yes or no, not '" + v + "'");
        series_of = k == "series-of" ? yes : !yes;
    }
    return Status::success();
}

}  // namespace volio::series
