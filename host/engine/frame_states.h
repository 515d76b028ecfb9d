// frame_states.h — frames that are the same frame: two frames whose evaluated state is equal
// (every motion group's transform, every deforming mesh's shape, every animated material's
// reflectance and emission, every light) have the same light, so a solve keeps one state for
// them. A camera's motion changes no state: a walk through a still building is one state.
#pragma once
#include <cstdint>
#include <vector>

namespace mflm {

struct PatchScene;
struct FrameRange;

struct FrameStates {
    std::vector<std::uint32_t> of_frame;  // per frame of the range (0-based): its state
    std::vector<int> first_frame;         // per state: the first frame (0-based) holding it
    std::vector<std::uint64_t> hash;      // per state: the hash of its state (parts of a solve match them)
    int count() const { return int(first_frame.size()); }
    bool every_frame_its_own() const { return first_frame.size() == of_frame.size(); }
};

// The distinct states of ps's frames, in order of first appearance (state s's first frame is
// before state s + 1's). Equal means equal to the bit: a hash of each frame's state, then the
// frames of equal hashes compared whole.
FrameStates find_frame_states(const PatchScene& ps);

// Keeps one frame of each state in ps's per-frame tables (motion groups' transforms and boxes,
// deforming meshes' groups and corners, animated materials' rows, lights), so the engine's
// frame f is state f; ps.states holds the table back to the frames. A scene solved this way
// gives every frame the very numbers it gets solved alone.
void keep_distinct_states(PatchScene& ps);

// Keeps frames `part` (within ps.frames) of every per-frame table, before keep_distinct_states:
// a scene meshed over its whole animation and cut to a part solves the part's frames exactly as
// the whole solve does (the same patches, line space and lights: frame parts merge bit for bit).
// deformed_kept: the deforming meshes' corners and areas are the part's already (prepare_patch_scene).
void keep_frames(PatchScene& ps, const FrameRange& part, bool deformed_kept = false);

}  // namespace mflm
