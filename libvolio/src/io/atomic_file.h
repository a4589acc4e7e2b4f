// Output that never leaves a partial file. The bytes go to an unnamed file
// (O_TMPFILE) in the destination's folder; commit() fsyncs it and gives it its
// name with linkat (an existing destination: a hidden temporary name, renamed
// over it). A process killed before that, even by SIGKILL, leaves nothing
// behind. Where the file system refuses O_TMPFILE the file is a named
// temporary (.NAME.volio-XXXXXX) from the start, renamed at commit. Destroying
// an uncommitted AtomicFile removes what it wrote. spec/output.md has the
// protocol step by step.
//
// Every temporary name of the process is in a table that a handler of SIGINT,
// SIGTERM and SIGHUP empties (remove_temporaries_on_signals()); a name is
// given, renamed or removed with those signals held back in that thread, so
// the handler sees the table whole and a set of files is renamed whole.
//
// What the destination is decides how it is written (classify_output):
// - nothing yet, or a regular file: the file in its folder, named over it;
// - a symbolic link (or a chain of them) to a regular file: the same beside the
//   link's final target, which is replaced; the link stays a link;
// - a FIFO or a character device (/dev/null, a pipe's /dev/stdout): a stream,
//   written directly (nothing to rename; a stream replaces nothing, so
//   --no-clobber does not refuse it);
// - a folder, a socket, a block device, a dangling link: refused (output_failed).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "volio/io.h"
#include "volio/source.h"

namespace volio {

// Where writing `path` goes, and the file a rename replaces (the path itself,
// or the real path of a symbolic link's target). Errors: output_failed for a
// destination that cannot be written, output_exists for --no-clobber.
struct OutputTarget {
    OutputKind kind = OutputKind::file;
    std::string target;
};
Result<OutputTarget> classify_output(const std::string& path, bool no_clobber);

// Installs handlers of SIGINT, SIGTERM and SIGHUP that remove every temporary
// file of the process (unlink only: async-signal-safe), then end it by the
// same signal (a shell shows exit status 128 + N). A signal that is ignored
// when this is called (nohup, a background job) stays ignored. For programs:
// the volio CLI calls it first thing; the library never installs handlers.
void remove_temporaries_on_signals();

class AtomicFile final : public Sink {
public:
    // `one_of_set`: this file is one of several written all or nothing (slices,
    // a detached header and its data); a stream destination is then refused
    // (unsupported), as it cannot be taken back.
    static Result<std::unique_ptr<AtomicFile>> create(const std::string& path, bool no_clobber,
                                                      bool one_of_set = false);
    // The bytes go to `fd` (stdout) as they come; commit() flushes; the
    // descriptor stays open. `name` is for messages.
    static std::unique_ptr<AtomicFile> stream(int fd, std::string name);
    ~AtomicFile() override;
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& name() const override { return path_; }
    Status write(std::span<const std::byte> bytes) override;
    using Sink::write;
    std::uint64_t written() const override { return written_; }
    bool seekable() const override { return !direct_; }
    Status overwrite(std::uint64_t offset, std::span<const std::byte> bytes) override;
    Status truncate(std::uint64_t size) override;
    // The temporary's name: "" while the file is unnamed (O_TMPFILE).
    const std::string& temp_path() const { return temp_; }
    // Written through an unnamed file (O_TMPFILE): nothing to remove if killed.
    bool unnamed() const { return unnamed_; }
    // The file commit() replaces: name(), or a symbolic link's target.
    const std::string& target() const { return target_; }
    // Written straight to a stream (no temporary, no rename).
    bool direct() const { return direct_; }

    // No fsync of the file or its folder at commit(): still all or nothing for
    // anyone who reads it (the rename is atomic; a killed process leaves the
    // old file), but a power cut may lose it. For outputs that are a cache,
    // made again when missing: thumbnails, whose fsync was half their time.
    void skip_sync() { sync_ = false; }

    // Files: flush, give the file the destination's permissions, fsync, name it
    // (link or rename; --no-clobber: fails with output_exists if the name
    // exists by then), fsync the folder. Streams: flush (and close what
    // create() opened).
    Status commit();

    // Several files as one (commit_files.h): each flushed and fsynced first;
    // then all named, the signals held back until the last; a failing rename
    // removes the ones already named (their targets).
    static Status commit_all(std::span<AtomicFile* const> files);
    // One file of a set is complete (nothing may be written after): flushed
    // and fsynced now. An unnamed file stays open for commit_all() while the
    // process has descriptors to spare (a quarter of RLIMIT_NOFILE over all
    // such files); beyond that it is linked to a temporary name and closed, so
    // that a stack of thousands of slices can be written.
    Status finish();

private:
    AtomicFile(std::string path, std::string target, std::string temp, int fd, bool no_clobber, bool direct,
               bool owns_fd, bool unnamed);
    Status flush();
    Status write_all(const std::byte* p, std::size_t n);
    Error fail(const std::string& what, int err) const;
    // Flush, permissions, fsync (once).
    Status prepare();
    // The rename (or link) onto the target; signals held back by the caller.
    Status publish();
    Status link_to_temporary();
    void close_fd();

    std::string path_, target_, temp_;
    int fd_ = -1;
    int slot_ = -1;  // temp_'s place in the table of temporaries
    bool no_clobber_ = false;
    bool direct_ = false;
    bool owns_fd_ = true;
    bool unnamed_ = false;
    bool prepared_ = false;
    bool sync_ = true;
    bool held_open_ = false;  // finished and unnamed, counted in the descriptors held open
    bool committed_ = false;
    std::uint64_t written_ = 0;
    std::vector<std::byte> buf_;
};

}  // namespace volio
