// line_batch.h — one batch of global lines through the kernels: static hits of every line, and
// the frame-labelled dynamic hits of the lines that cross a motion volume, each line's lists
// sorted along it. Lines with more hits than a kernel keeps are redone exactly by the C++
// reference, and buffers that fill up are grown and the launch repeated: no hit is ever dropped.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "cl/cl_context.h"
#include "engine/line_params.h"
#include "engine/patch_scene.h"

namespace mflm {

// A dynamic hit with its frame label (frame index within the solve).
struct FrameHit {
    std::uint32_t frame;
    MfHit hit;
};

// The hits of lines [first_line, first_line + n), each line's lists sorted along the line.
struct BatchHits {
    std::uint64_t first_line = 0;
    std::uint32_t n = 0;
    std::vector<std::uint32_t> static_offsets;  // n + 1
    std::vector<MfHit> static_hits;
    std::vector<std::uint32_t> dynamic_offsets;  // n + 1
    std::vector<FrameHit> dynamic_hits;          // per line: by frame, then along the line
    std::uint64_t overflow_lines = 0;            // redone on the host (more hits than the cap)
    std::uint64_t relaunches = 0;  // launches repeated because their hits outgrew the buffer
};

// Order of hits along a line: by t; at equal t a front hit comes before a back hit (the two
// sides of a double-sided surface face away from each other), then by patch for determinism.
inline bool hit_before(const MfHit& a, const MfHit& b) {
    if (a.t != b.t) return a.t < b.t;
    bool af = (a.patch_side & MF_FRONT_BIT) != 0, bf = (b.patch_side & MF_FRONT_BIT) != 0;
    if (af != bf) return af;
    return (a.patch_side & MF_PATCH_MASK) < (b.patch_side & MF_PATCH_MASK);
}

struct StageTimes {
    double line_generation = 0.0;  // first-shot rays made on the host (global lines are made
                                   // inside the intersection kernels, and count there)
    double intersect = 0.0;  // global-line generation + static and dynamic intersection
    double merge = 0.0;      // sorting and assembling the hit lists
    double transfer = 0.0;
    double first_shot = 0.0;  // emitter rays: intersection and deposit
    StageTimes& operator+=(const StageTimes& o) {
        line_generation += o.line_generation;
        intersect += o.intersect;
        merge += o.merge;
        transfer += o.transfer;
        first_shot += o.first_shot;
        return *this;
    }
};

class LineBatcher {
public:
    // Builds (or loads from the kept binaries) every program a LineBatcher uses, so that one
    // made later on `cl` finds them built.
    static void build_programs(ClContext& cl);
    // Frames [frame_offset, frame_offset + n_frames) of the scene's range are intersected.
    // bundle_side as for line_params.
    LineBatcher(ClContext& cl, const PatchScene& ps, std::uint64_t seed, int frame_offset,
                int n_frames, std::uint32_t bundle_side = 0);
    ~LineBatcher();
    // Global lines first_line .. first_line + n - 1 (bundle lines: the bundles' triangles
    // rasterized, see intersect_bundles.cl).
    void run(std::uint64_t first_line, std::uint32_t n, BatchHits& out, StageTimes& times);
    // Given rays (from emitters, lights, patches at the chain's end) of which only the first place
    // past the source counts (patch_rays.h, first_place); `from`: each ray's source patch
    // (kNoReceiver: a punctual light). Static hits are kept up to the first place past the
    // source (its cluster, kCoincidentT on); the motion groups are met only up to the first
    // static place, where a moving object may still come first -- the rest of a ray never
    // matters. `frames`: each
    // ray's own frame of the pass (MF_EVERY_FRAME: all), the one frame at which the motion
    // groups are met (a moving light's rays light their own frame only).
    void run_given(const std::vector<MfLine>& lines, const std::vector<std::uint32_t>& from,
                   BatchHits& out, StageTimes& times, const std::vector<std::uint32_t>* frames = nullptr);

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace mflm
