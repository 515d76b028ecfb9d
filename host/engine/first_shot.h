// first_shot.h — the first shot from emitters (Sbert et al.; paper, "Direct lighting
// optimization"): rays from every static emitter, cosine-distributed, and from every punctual
// light (light_sources.h), intersected with the static scene once and with every motion group at
// every frame; their first hit receives the power. A moving light is shot at each frame apart.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "engine/line_batch.h"
#include "engine/multipath_transfer.h"
#include "engine/patch_scene.h"
#include "engine/visibility_list.h"

namespace mflm {

// Which patches the first shot covers: static emitters. Moving emitters keep their emission in
// the global lines' exit counters (their rays would differ at every frame).
std::vector<std::uint8_t> first_shot_emitters(const PatchScene& ps);

struct FirstShotCounts {
    std::uint64_t rays = 0;
    std::uint64_t received = 0;  // (ray, frame) pairs whose first hit took the power
};

// Shoots `rays` rays (split among the emitters and lights by power; a moving light's share at
// every frame) and deposits what the first hit of each frame receives (MultipathCounters::
// deposit); `global_lines` is the N of the pass that follows (bundles: the lines expected to meet
// the box); the counters' frames are frames frame_offset.. of the scene's range; roles are
// patch_roles(ps).
// A source's ray is drawn from the counter-based generator at index first_ray + its place among
// the rays (stream 1 for patches; for a light, a stream drawn from its pose at the frame), so the
// same rays come out for any frame subset, and disjoint ranges are independent.
FirstShotCounts first_shot(const PatchScene& ps, LineBatcher& batcher, std::uint64_t seed,
                           std::uint64_t first_ray, std::uint64_t rays, double global_lines,
                           const std::vector<std::uint8_t>& emitters, const PatchRoles& roles,
                           MultipathCounters& counters, int frame_offset, std::uint32_t batch,
                           StageTimes& times, const std::function<void(std::uint64_t)>& progress = {});

}  // namespace mflm
