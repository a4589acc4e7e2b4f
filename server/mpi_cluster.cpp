// The MPI ranks of volio-render-server (mpi_cluster.h).
#include "mpi_cluster.h"

#include <mpi.h>

#include <chrono>
#include <climits>
#include <cstdint>
#include <vector>

#include "remote/protocol.h"
#include "remote/section.h"

namespace volio::server {

namespace {

using namespace render::remote;
using render::Intermediate;
using Clock = std::chrono::steady_clock;

enum Command : std::uint64_t { quit_cmd = 0, volume_cmd = 1, frame_cmd = 2 };

// MPI counts are ints: a buffer goes in pieces of at most 1 GiB.
void bcast_bytes(void* data, std::uint64_t n) {
    auto* p = static_cast<unsigned char*>(data);
    constexpr std::uint64_t piece = std::uint64_t{1} << 30;
    for (std::uint64_t at = 0; at < n; at += piece)
        MPI_Bcast(p + at, static_cast<int>(std::min(piece, n - at)), MPI_BYTE, 0, MPI_COMM_WORLD);
}

void bcast_command(std::uint64_t cmd, std::vector<std::byte>& bytes) {
    std::uint64_t head[2] = {cmd, bytes.size()};
    MPI_Bcast(head, 2, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    bcast_bytes(bytes.data(), bytes.size());
}

std::vector<std::byte> frame_message(const render::Options& o, double root_share) {
    Writer w;
    const auto opts = encode_options(o);
    FrameRequest f;
    f.frame = o.frame;
    f.camera = o.camera;
    const auto view = encode(f);
    const auto tf = encode(TfMessage{o.tf});
    for (const auto* part : {&opts, &view, &tf}) {
        w.u64(part->size());
        w.bytes(*part);
    }
    w.f64(root_share);
    w.u64(o.memory_budget);
    return std::move(w.data());
}

Result<render::Options> read_frame_message(std::span<const std::byte> b, double& root_share) {
    Reader r(b, "frame command");
    std::span<const std::byte> parts[3];
    for (auto& p : parts) p = r.bytes(r.u64());
    root_share = r.f64();
    const std::uint64_t budget = r.u64();
    if (Status s = r.finish(); !s) return s.error();
    auto o = decode_options(parts[0]);
    if (!o) return o.take_error();
    auto f = decode_frame(parts[1]);
    if (!f) return f.take_error();
    auto tf = decode_tf(parts[2]);
    if (!tf) return tf.take_error();
    o->camera = f->camera;
    o->frame = f->frame;
    o->tf = std::move(tf->tf);
    o->memory_budget = budget;
    return o;
}

// Every rank after compositing: whether all succeeded, then (when the frame
// is not blank) the sections into the root's image, one MPI datatype per row.
bool gather_sections(Intermediate& im, const Result<render::WarpSetup>& setup, int rank, int ranks, double root_share) {
    int ok = setup ? 1 : 0, all = 0;
    MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    if (!all || setup->blank || im.h == 0 || im.w == 0) return all != 0;
    MPI_Datatype row;
    MPI_Type_contiguous(im.w * 4, MPI_FLOAT, &row);
    MPI_Type_commit(&row);
    std::vector<int> counts(static_cast<std::size_t>(ranks)), displs(static_cast<std::size_t>(ranks));
    for (int r = 0; r < ranks; ++r) {
        const render::RowSection s = section_of(im.h, r, ranks, root_share);
        counts[static_cast<std::size_t>(r)] = s.end - s.first;
        displs[static_cast<std::size_t>(r)] = s.first;
    }
    const render::RowSection mine = section_of(im.h, rank, ranks, root_share);
    float* own = im.rgba.data() + static_cast<std::size_t>(mine.first) * im.w * 4;
    MPI_Gatherv(rank == 0 ? MPI_IN_PLACE : own, mine.end - mine.first, row, im.rgba.data(), counts.data(), displs.data(),
                row, 0, MPI_COMM_WORLD);
    MPI_Type_free(&row);
    return true;
}

}  // namespace

Status MpiCluster::share(const Volume& v) {
    if (ranks_ == 1) return Status::success();
    std::vector<std::byte> spec = encode_spec(v.spec);
    bcast_command(volume_cmd, spec);
    for (const FrameBuffer& f : v.frames) bcast_bytes(const_cast<std::byte*>(f.data()), f.size());
    return Status::success();
}

Result<render::WarpSetup> MpiCluster::frame(const render::Options& o, double root_share, SectionRenderer& root,
                                            FrameTimes& times) {
    if (ranks_ > 1) {
        std::vector<std::byte> msg = frame_message(o, root_share);
        bcast_command(frame_cmd, msg);
    }
    const auto t0 = Clock::now();
    auto setup = root.composite(o, [&](int h) { return section_of(h, 0, ranks_, root_share); });
    const auto t1 = Clock::now();
    bool ok = ranks_ == 1 ? static_cast<bool>(setup) : gather_sections(root.intermediate(), setup, 0, ranks_, root_share);
    const auto t2 = Clock::now();
    times.composite_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    times.gather_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();
    if (!setup) return setup.take_error();
    if (!ok) return make_error(Errc::internal, "", std::nullopt, "a rank failed to composite its section");
    setup->rows = {0, root.intermediate().h};
    return setup;
}

void MpiCluster::quit() {
    if (ranks_ == 1) return;
    std::vector<std::byte> none;
    bcast_command(quit_cmd, none);
}

void worker_loop(int rank, int ranks) {
    std::unique_ptr<Volume> volume;
    std::unique_ptr<SectionRenderer> renderer;
    for (;;) {
        std::uint64_t head[2] = {0, 0};
        MPI_Bcast(head, 2, MPI_UINT64_T, 0, MPI_COMM_WORLD);
        std::vector<std::byte> bytes(head[1]);
        bcast_bytes(bytes.data(), bytes.size());
        if (head[0] == quit_cmd) return;
        if (head[0] == volume_cmd) {
            renderer.reset();
            volume.reset();
            auto spec = decode_spec(bytes, ~std::uint64_t{0});
            // The root sent a spec it accepted; one that fails here cannot be received.
            if (!spec) MPI_Abort(MPI_COMM_WORLD, 70);
            volume = std::make_unique<Volume>(Volume::allocate(*spec));
            for (FrameBuffer& f : volume->frames) bcast_bytes(f.data(), f.size());
            renderer = std::make_unique<SectionRenderer>(*volume);
            continue;
        }
        double root_share = 0.5;
        auto o = read_frame_message(bytes, root_share);
        Result<render::WarpSetup> setup = o ? Result<render::WarpSetup>(make_error(Errc::internal, "", std::nullopt, "no volume"))
                                            : Result<render::WarpSetup>(o.error());
        if (o && renderer)
            setup = renderer->composite(*o, [&](int h) { return section_of(h, rank, ranks, root_share); });
        Intermediate empty;
        gather_sections(renderer ? renderer->intermediate() : empty, setup, rank, ranks, root_share);
    }
}

}  // namespace volio::server
