#include "test_support.h"

#include <fcntl.h>
#include <openssl/evp.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>

#include "model/dispatch.h"

extern char** environ;

namespace volio::test {

namespace fs = std::filesystem;

fs::path corpus_dir() {
    const char* env = std::getenv("VOLIO_CORPUS_DIR");
    fs::path p = env && *env ? fs::path(env) : fs::path(VOLIO_CORPUS_DIR);
    std::error_code ec;
    return fs::is_directory(p, ec) ? p : fs::path();
}

fs::path samples_dir() { return fs::path(VOLIO_SAMPLES_DIR); }

namespace {
std::string trim(const std::string& s) {
    auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return "";
    auto e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

// "| a | b | c |" -> {"a", "b", "c"}
std::vector<std::string> split_row(const std::string& line) {
    std::vector<std::string> cells;
    std::string cur;
    for (std::size_t i = 1; i < line.size(); ++i) {
        if (line[i] == '|') {
            cells.push_back(trim(cur));
            cur.clear();
        } else {
            cur += line[i];
        }
    }
    return cells;
}
}  // namespace

std::vector<ManifestRow> read_manifest_table(const fs::path& path,
                                             const std::vector<std::string>& required,
                                             std::string& problem) {
    std::ifstream in(path);
    if (!in) {
        problem = "cannot read " + path.string();
        return {};
    }
    std::vector<std::string> cols;
    std::vector<ManifestRow> rows;
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("| ", 0) != 0) continue;
        auto cells = split_row(line);
        if (cols.empty()) {
            cols = cells;
            continue;
        }
        if (cells.size() < cols.size()) continue;  // the |---| line has as many; short rows are prose
        ManifestRow r;
        for (std::size_t i = 0; i < cols.size(); ++i) r[cols[i]] = cells[i];
        rows.push_back(std::move(r));
    }
    if (cols.empty()) problem = "no table in " + path.string();
    for (const auto& need : required)
        if (std::find(cols.begin(), cols.end(), need) == cols.end())
            problem = "MANIFEST has no column '" + need + "'";
    return rows;
}

std::string manifest_sha(const std::string& cell) {
    if (cell.size() < 64 || (cell.size() > 64 && cell[64] != ' ')) return "";
    for (std::size_t i = 0; i < 64; ++i)
        if (!std::isdigit(static_cast<unsigned char>(cell[i])) && !(cell[i] >= 'a' && cell[i] <= 'f')) return "";
    return cell.substr(0, 64);
}

namespace {
std::string to_hex(const unsigned char* md, unsigned len) {
    static const char* hex = "0123456789abcdef";
    std::string s;
    for (unsigned i = 0; i < len; ++i) {
        s += hex[md[i] >> 4];
        s += hex[md[i] & 15];
    }
    return s;
}
}  // namespace

std::string sha256_hex(const void* data, std::size_t n) {
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    EVP_Digest(data, n, md, &len, EVP_sha256(), nullptr);
    return to_hex(md, len);
}

std::string volume_sha256(const Volume& v) {
    EVP_MD_CTX* ctx = EVP_MD_CTX_new();
    EVP_DigestInit_ex(ctx, EVP_sha256(), nullptr);
    for (const auto& f : v.frames) EVP_DigestUpdate(ctx, f.data(), f.size());
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int len = 0;
    EVP_DigestFinal_ex(ctx, md, &len);
    EVP_MD_CTX_free(ctx);
    return to_hex(md, len);
}

std::vector<std::byte> read_file_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::vector<std::byte> out(c.size());
    if (!c.empty()) std::memcpy(out.data(), c.data(), c.size());
    return out;
}

void write_file_bytes(const fs::path& p, const std::vector<std::byte>& bytes) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

TempDir::TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "volio-test-XXXXXX").string();
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed");
    path_ = buf.data();
}

TempDir::~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
}

Volume pattern_volume(std::uint64_t nx, std::uint64_t ny, std::uint64_t nz, std::uint64_t frames,
                      std::uint32_t channels, SampleType type, std::uint32_t seed) {
    Spec s;
    s.dims = {nx, ny, nz};
    s.frames = frames;
    s.type = type;
    s.set_channels(channels);
    s.reset_ranges();
    Volume v = Volume::allocate(s);
    std::mt19937 rng(seed);
    visit_sample_type(type, [&](auto tag) {
        using T = decltype(tag);
        for (std::size_t f = 0; f < v.frames.size(); ++f) {
            auto smp = v.samples<T>(f);
            for (std::size_t i = 0; i < smp.size(); ++i) {
                std::uint32_t r = rng();
                if constexpr (std::is_floating_point_v<T>) {
                    // Values with many significant bits, both signs, several magnitudes.
                    double m = static_cast<double>(r) / 4294967296.0 - 0.5;
                    smp[i] = static_cast<T>(m * std::pow(10.0, static_cast<int>(r % 7) - 3));
                } else {
                    smp[i] = static_cast<T>(r ^ (r >> 16));
                }
            }
        }
    });
    return v;
}

Volume subsample(const Volume& full, std::uint64_t frame, const std::array<std::uint64_t, 3>& step) {
    Spec s = full.spec;
    s.frames = 1;
    std::array<std::uint64_t, 3> off{};
    for (int a = 0; a < 3; ++a) {
        s.dims[a] = (full.spec.dims[a] - 1) / step[a] + 1;
        off[a] = (full.spec.dims[a] - 1) % step[a] / 2;
    }
    Volume v = Volume::allocate(s);
    const std::size_t bpv = s.bytes_per_voxel();
    const std::byte* in = full.frames[frame].data();
    std::byte* out = v.frames[0].data();
    for (std::uint64_t z = 0; z < s.dims[2]; ++z)
        for (std::uint64_t y = 0; y < s.dims[1]; ++y)
            for (std::uint64_t x = 0; x < s.dims[0]; ++x, out += bpv) {
                const std::uint64_t i = ((off[2] + z * step[2]) * full.spec.dims[1] + off[1] + y * step[1]) *
                                            full.spec.dims[0] +
                                        off[0] + x * step[0];
                std::memcpy(out, in + i * bpv, bpv);
            }
    return v;
}

::testing::AssertionResult same_voxels(const Volume& a, const Volume& b) {
    if (a.spec.dims != b.spec.dims) return ::testing::AssertionFailure() << "dims differ";
    if (a.spec.frames != b.spec.frames || a.frames.size() != b.frames.size())
        return ::testing::AssertionFailure() << "frame counts differ: " << a.spec.frames << " vs "
                                             << b.spec.frames;
    if (a.spec.channels.size() != b.spec.channels.size())
        return ::testing::AssertionFailure() << "channel counts differ";
    if (a.spec.type != b.spec.type)
        return ::testing::AssertionFailure() << "types differ: " << sample_type_name(a.spec.type)
                                             << " vs " << sample_type_name(b.spec.type);
    for (std::size_t f = 0; f < a.frames.size(); ++f) {
        if (a.frames[f].size() != b.frames[f].size())
            return ::testing::AssertionFailure() << "frame " << f << " sizes differ";
        if (std::memcmp(a.frames[f].data(), b.frames[f].data(), a.frames[f].size()) != 0) {
            std::size_t i = 0;
            while (a.frames[f].data()[i] == b.frames[f].data()[i]) ++i;
            return ::testing::AssertionFailure() << "frame " << f << " differs at byte " << i;
        }
    }
    return ::testing::AssertionSuccess();
}

bool cap_address_space(std::size_t extra) {
    long pages = 0;
    if (FILE* f = std::fopen("/proc/self/statm", "r")) {
        if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
        std::fclose(f);
    }
    if (pages <= 0) return false;
    rlim_t cap = static_cast<rlim_t>(pages) * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) +
                 static_cast<rlim_t>(extra);
    struct rlimit rl {cap, cap};
    return ::setrlimit(RLIMIT_AS, &rl) == 0;
}

namespace {
std::string slurp_fd(int fd) {
    std::string s;
    char buf[65536];
    ssize_t n;
    while ((n = ::read(fd, buf, sizeof buf)) > 0) s.append(buf, static_cast<std::size_t>(n));
    return s;
}
}  // namespace

CommandResult run_cli(const std::vector<std::string>& args) { return run_program(VOLIO_CLI, args); }

CommandResult run_program(const std::string& program, const std::vector<std::string>& args,
                          const std::vector<std::string>& env) {
    TempDir tmp;
    std::string out_path = (tmp / "stdout").string(), err_path = (tmp / "stderr").string();
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    std::vector<std::string> argv_s{program};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid;
    CommandResult r;
    std::vector<std::string> env_s = env;
    for (char** e = environ; *e; ++e) {
        const std::string_view var(*e);
        const bool replaced = std::any_of(env.begin(), env.end(), [&](const std::string& v) {
            return v.substr(0, v.find('=') + 1) == var.substr(0, var.find('=') + 1);
        });
        if (!replaced) env_s.emplace_back(var);
    }
    std::vector<char*> envp;
    for (auto& e : env_s) envp.push_back(e.data());
    envp.push_back(nullptr);
    if (posix_spawn(&pid, program.c_str(), &fa, nullptr, argv.data(), envp.data()) != 0) {
        posix_spawn_file_actions_destroy(&fa);
        return r;
    }
    posix_spawn_file_actions_destroy(&fa);
    int status = 0;
    ::waitpid(pid, &status, 0);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    int fo = ::open(out_path.c_str(), O_RDONLY), fe = ::open(err_path.c_str(), O_RDONLY);
    r.out = slurp_fd(fo);
    r.err = slurp_fd(fe);
    ::close(fo);
    ::close(fe);
    return r;
}

}  // namespace volio::test
