// memory_plan.h — what a solve will hold before it allocates: the part that does not depend on
// how many frames are solved together (the scene, hierarchies, every frame's sums and answers,
// the output, the runtime and the batches in flight) and the part each frame solved together
// adds (its counters). A solve over the limit is split into groups of frames that fit (the same
// lines in every group, so the same answer), or refused when one frame cannot fit.
#pragma once
#include <cstdint>
#include <string>

#include "engine/patch_scene.h"
#include "engine/solver.h"

namespace mflm {

struct MemoryPlan {
    std::uint64_t limit = 0;      // bytes the solve may use
    std::uint64_t fixed = 0;      // bytes held whatever the group
    std::uint64_t per_frame = 0;  // bytes each frame solved together adds
    int frames = 0;               // frames (states) the solve holds
    std::uint64_t least_patches = 0;  // the patches it was made for (before meshing: the fewest)
    int group = 0;                // the most frames together that fit (at most `frames`); 0: not one
    std::uint64_t need(int g) const { return fixed + per_frame * std::uint64_t(g); }
};

// How many times the solve's big tables (answers, counters, the pass's sums) may be in memory at
// once: once; again in a checkpoint's snapshot; again in the checkpoint a resumed solve read.
int table_copies(bool checkpoints, bool resuming);

// The plan of solving ps with opt under `limit` bytes; `in_use`: what the process holds already
// (the scene and its patches, without the OpenCL runtime: runtime_excluded); `copies`:
// table_copies.
MemoryPlan plan_memory(const PatchScene& ps, const SolveOptions& opt, std::uint64_t limit,
                       std::uint64_t in_use, int copies);

// The resident bytes `rss` of a process whose OpenCL device is open and its programs loaded,
// less that runtime's share, which the plan counts on its own (about 80 MB of libraries and
// state for PoCL).
std::uint64_t runtime_excluded(std::uint64_t rss);

// The sizes a plan is made from: patches, frames (states) solved, animated rows, and the bytes
// held already (the scene, its patches and hierarchies).
struct SolveSizes {
    double patches = 0.0;
    int frames = 1;
    double rows = 0.0;
    double held = 0.0;
};
MemoryPlan plan_sizes(const SolveSizes& sizes, const SolveOptions& opt, std::uint64_t limit, int copies);

// The least a solve of `scene` cut at `patch_size` can need, known before meshing: the fewest
// patches its area allows, the fewest states its meshes' motion allows. A plan without room for
// one frame here is refused in seconds, not after minutes of meshing.
MemoryPlan plan_before_meshing(const Scene& scene, const FrameRange& frames, float patch_size,
                               const SolveOptions& opt, std::uint64_t limit, std::uint64_t in_use,
                               int copies);

// The frames solved together that opt asks for (its group, or every frame), at most ps's.
int requested_group(const PatchScene& ps, const SolveOptions& opt);

// "12.3 GB": bytes for a message.
std::string gigabytes(std::uint64_t bytes);

// Throws InputError, naming the figures and what to change, when not even one frame fits (or
// the answers of every frame alone are over the limit).
void refuse_unless_one_frame_fits(const MemoryPlan& plan, std::size_t patches);

}  // namespace mflm
