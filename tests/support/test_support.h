// Shared helpers for the test suites: corpus lookup, checksums, temporary
// folders, synthetic volumes, and running the CLI.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "volio/volume.h"

namespace volio::test {

// ../shared/corpus (or $VOLIO_CORPUS_DIR); empty when missing.
std::filesystem::path corpus_dir();
// Skips the calling test with a message when the corpus is missing.
#define VOLIO_REQUIRE_CORPUS()                                                          \
    do {                                                                                \
        if (::volio::test::corpus_dir().empty())                                        \
            GTEST_SKIP() << "shared corpus not found (set VOLIO_CORPUS_DIR); skipping"; \
    } while (0)

std::filesystem::path samples_dir();

// The table of a corpus MANIFEST.md: one map (column name -> cell, trimmed)
// per row. Sets `problem` when the file is unreadable or lacks a `required` column.
using ManifestRow = std::map<std::string, std::string>;
std::vector<ManifestRow> read_manifest_table(const std::filesystem::path& path,
                                             const std::vector<std::string>& required,
                                             std::string& problem);
// The 64 hex digits a checksum cell starts with ("<sha> dump=yes"), or "".
std::string manifest_sha(const std::string& cell);

// Lower-case hex SHA-256.
std::string sha256_hex(const void* data, std::size_t n);
// SHA-256 of every frame of `v` concatenated (host order, which is the
// corpus MANIFEST's little-endian layout on the machines we test on).
std::string volume_sha256(const Volume& v);

std::vector<std::byte> read_file_bytes(const std::filesystem::path& p);
void write_file_bytes(const std::filesystem::path& p, const std::vector<std::byte>& bytes);

// A fresh empty folder under the system temp dir, removed when destroyed.
class TempDir {
public:
    TempDir();
    ~TempDir();
    const std::filesystem::path& path() const { return path_; }
    std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
    std::filesystem::path path_;
};

// A volume of the given shape whose samples follow a deterministic pattern
// that exercises every byte (different per voxel, channel and frame).
Volume pattern_volume(std::uint64_t nx, std::uint64_t ny, std::uint64_t nz,
                      std::uint64_t frames, std::uint32_t channels, SampleType type,
                      std::uint32_t seed = 1);

// Frame `frame` of `full` sampled as OpenedVolume::read_strided promises (every
// step[a]-th voxel from ((n - 1) mod step) / 2), voxels only: the spec's other
// fields are full's.
Volume subsample(const Volume& full, std::uint64_t frame, const std::array<std::uint64_t, 3>& step);

// True when the two volumes have the same dims, frames, channels, type and bytes.
::testing::AssertionResult same_voxels(const Volume& a, const Volume& b);

// Set when the tests run under AddressSanitizer, which cannot live with RLIMIT_AS.
#if defined(__SANITIZE_ADDRESS__)
#define VOLIO_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VOLIO_TEST_ASAN 1
#endif
#endif

// In a forked child: caps the address space at what is mapped now plus
// `extra` bytes, so any large allocation fails. False when it cannot.
bool cap_address_space(std::size_t extra);

struct CommandResult {
    int exit_code = -1;
    std::string out, err;
};
// Runs the built `volio` CLI with `args` (no shell), capturing stdout/stderr.
CommandResult run_cli(const std::vector<std::string>& args);
// Runs `program` likewise, with `env` ("NAME=value") added to the environment.
CommandResult run_program(const std::string& program, const std::vector<std::string>& args,
                          const std::vector<std::string>& env = {});

}  // namespace volio::test
