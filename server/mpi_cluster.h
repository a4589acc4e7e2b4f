// The ranks of volio-render-server under MPI (spec/remote.md §4): the root
// broadcasts each command (a volume once per upload, then frames), every rank
// composites its scanline section, and the sections are gathered into place in
// the root's intermediate image.
#pragma once

#include <memory>

#include "remote/server.h"

namespace volio::server {

// The root's side: the commands it sends and the frame it gathers.
class MpiCluster : public render::remote::Cluster {
public:
    explicit MpiCluster(int ranks) : ranks_(ranks) {}
    int ranks() const override { return ranks_; }
    Status share(const Volume& volume) override;
    Result<render::WarpSetup> frame(const render::Options& o, double root_share, render::remote::SectionRenderer& root,
                                    render::remote::FrameTimes& times) override;
    void quit();  // the other ranks leave worker_loop()

private:
    int ranks_;
};

// Every rank but the root: commands until the root quits.
void worker_loop(int rank, int ranks);

}  // namespace volio::server
