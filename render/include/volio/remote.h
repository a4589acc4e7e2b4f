// Remote rendering (spec/remote.md): a volio-render-server composites the
// shear-warp's intermediate image on an MPI job; RemoteRenderer sends it the
// volume (or names one under the server's --data-root), the transfer function,
// the options and the view, and warps what comes back. The image is the one
// Renderer draws for the same options, bit for bit. Beside Renderer: the
// shear-warp modes (shearwarp, preint, mip), orthographic and perspective,
// without the opaque cut face.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "volio/error.h"
#include "volio/limits.h"
#include "volio/render.h"
#include "volio/volume.h"

namespace volio::render {

struct RemoteOptions {
    std::string endpoint;              // HOST:PORT
    std::optional<std::string> token;  // the server's token (read_token_file), when it wants one
    double timeout_s = 60;             // connecting, and waiting for any reply
    // The largest intermediate image accepted (pixels * 16 bytes) and volume
    // spec a server may describe.
    std::uint64_t max_memory = Limits::default_max_total_bytes();
};

// One frame's stages in milliseconds (spec/remote.md: the seed's Figures 5.6-5.12).
struct RemoteTimes {
    double composite_ms = 0;  // the root's own section
    double gather_ms = 0;     // the root waiting for and receiving the other sections
    double encode_ms = 0;
    double transfer_ms = 0;   // request to result, less the server's three stages
    double decode_ms = 0;
    double warp_ms = 0;
    double frame_ms = 0;      // request to image
    std::uint64_t encoded_bytes = 0, raw_bytes = 0;
    std::string encoding;     // none, rle or window
    int ranks = 0;
};

class RemoteRenderer {
public:
    // Connects, says hello and authenticates (HMAC over the server's nonce).
    static Result<std::unique_ptr<RemoteRenderer>> connect(const RemoteOptions& options);
    ~RemoteRenderer();
    RemoteRenderer(const RemoteRenderer&) = delete;
    RemoteRenderer& operator=(const RemoteRenderer&) = delete;

    // The volume frames are rendered from: uploaded (every time step), or a
    // path under the server's --data-root read there (one time step; the spec
    // it read is returned). Replaces the previous one.
    Status upload(const Volume& volume);
    Result<Spec> open_path(const std::string& path, std::uint64_t frame);

    // One frame: send() then receive().
    Result<Image> render(const Options& options, RemoteTimes* times = nullptr);
    // Pipelining: frames sent are answered in order; send the next view
    // before receiving the last to overlap the network with compositing.
    Status send(const Options& options);
    Result<Image> receive(RemoteTimes* times = nullptr);

private:
    struct Impl;
    explicit RemoteRenderer(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// The token in a token file (one trailing newline dropped; at least 16 bytes).
Result<std::string> read_token_file(const std::string& path);

}  // namespace volio::render
