// patch_scene.h — the scene ready for the solver: patches (structure of arrays), the static BVH in
// world space, every motion group with its own BVH, per-frame matrices and motion volume, and the
// punctual lights.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "accel/bvh.h"
#include "engine/frame_states.h"
#include "engine/light_sources.h"
#include "meshing/patch_mesher.h"
#include "scene/scene.h"

namespace mflm {

// Which frames a solve covers: frame numbers first..last at `fps` (frame f is time f / fps).
struct FrameRange {
    int first = 0;
    int last = 0;
    float fps = 24.0f;
    int count() const { return last - first + 1; }
    float time(int f) const { return static_cast<float>(f) / fps; }
};

// Limits that turn an absurd input into a clear error instead of an exhausted machine.
constexpr int kMaxFrames = 1000000;     // frames of one solve (kMaxPatches: patch_mesher.h)
// the default patch size gives about 4000 patches of equal area, and at most this many cuts
constexpr double kDefaultPatchBudget = 250000.0;
// A static patch partly covered by a surface closer than this share of the patch size (a lamp
// under a ceiling, a rug, a frame on a wall) is cut in four, down to kContactLevels times: with
// one radiosity over the whole patch, light received in the covered part would leave through the
// open part (a lamp 0.1 mm under a ceiling lit a Cornell box 20% too bright).
constexpr float kContactGap = 0.1f;
constexpr int kContactLevels = 5;

// Default frames of a scene: 0 .. ceil(duration * fps).
FrameRange default_frames(const Scene& scene, float fps);

// A set of nodes moving together, intersected in its own space (paper: "forward and inverse
// transformation for each group of objects moving with the same motion specification").
// "Per frame" here and in the tables below: per frame of the range as meshed, per state once
// keep_distinct_states has cut them (engine/frame_states.h).
struct MotionGroup {
    int node = -1;
    Bvh bvh;                            // local space
    std::vector<MfAffine> forward;      // per frame of the range: local -> world
    std::vector<MfAffine> inverse;      // per frame: world -> local
    std::vector<float> frame_boxes;     // per frame: world box, 6 floats (min xyz, max xyz)
    float volume_min[3], volume_max[3]; // motion volume: the box over every frame (only_frame: that one's)
    // a deforming mesh: one group per frame of the range, each holding that frame's shape and met
    // at that frame only (-1: a rigid group, met at every frame)
    int only_frame = -1;
    // A deforming mesh's groups share one set of per-frame tables, its first group's (the one its
    // patches name): the node's transforms and, at frame f, the box of frame f's shape. The others
    // hold none and name that group here (-1: the group holds its own), so a long animation's
    // tables grow with its frames, not their square. PatchScene::tables_of reads through it.
    int tables = -1;
};

// One glTF mesh node's patches, [first, first + count) in patch order.
struct MeshPatches {
    std::string name;
    int node = -1;
    std::uint32_t first = 0, count = 0;
    int group = -1;  // -1 static
};

// Patches whose material the animation changes (KHR_animation_pointer): their reflectance and
// emission at every frame of the range. For them PatchScene::reflectance and ::emission hold the
// greatest over the whole animation (Scene::material_greatest): what decides whether a patch ever
// reflects or emits, and an emitter's share of the first shot, alike for any frames solved.
struct MaterialFrames {
    std::vector<std::int32_t> row;                 // per patch: its row, -1 still; empty: no rows
    std::vector<std::uint32_t> patch;              // per row, the patch
    std::vector<glm::vec3> reflectance, emission;  // [frame][row]
    std::size_t rows() const { return patch.size(); }
    // the row of patch p, -1 when its material is still
    std::int32_t row_of(std::size_t p) const { return row.empty() ? -1 : row[p]; }
};

// Patches of deforming meshes (skins, morph weights animated): their corners, in their motion
// group's space, and their world areas at every frame of the range. A deforming node is a motion
// group per frame (MotionGroup::only_frame) sharing these patches; PatchScene::polygon holds the
// range's first frame's corners and ::area each patch's greatest area over the frames (what its
// power per crossing is reckoned from, never zero: a part may grow from nothing).
struct DeformedPatches {
    std::vector<std::int32_t> row;       // per patch: its row, -1 rigid; empty: nothing deforms
    std::vector<std::uint32_t> patch;    // per row, the patch
    std::vector<glm::vec3> corners;      // [frame][row][3]
    std::vector<float> area;             // [frame][row]
    std::size_t rows() const { return patch.size(); }
    std::int32_t row_of(std::size_t p) const { return row.empty() ? -1 : row[p]; }
};

struct PatchScene {
    FrameRange frames;
    // Frames that are the same frame (engine/frame_states.h): when set, the per-frame tables hold
    // one frame per state and the engine's frame f is state f; empty: every frame its own.
    FrameStates states;
    // the frames the engine solves: the distinct states, or every frame of the range
    int state_count() const { return states.first_frame.empty() ? frames.count() : states.count(); }
    float patch_size = 0.0f;

    // patches, structure of arrays
    std::vector<float> area;
    std::vector<glm::vec3> normal;       // world (static) or group space (dynamic; deforming: frame 0's)
    std::vector<glm::vec3> reflectance;  // (an animated material's: MaterialFrames)
    std::vector<glm::vec3> emission;     // exitance E (an animated material's: MaterialFrames)
    std::vector<std::int32_t> group;     // -1 static
    std::vector<PatchPolygon> polygon;   // corners in world (static) or group space
    // Cover: a surface within the contact gap in front of the patch nowhere, all over, or in part
    // (at the finest cut, straddling its outline); moving patches kOpen. The renderer keeps the
    // classes apart when it averages around a vertex.
    std::vector<std::uint8_t> cover;
    // The pieces the contact refinement cut from one patch, on one side and covered alike, share
    // their light: pool[p] is the first patch of p's pool (p itself for a patch not cut). The
    // cut keeps the covered and the open parts apart; pooling keeps the open part as little
    // noisy as the patch it was (a piece of a 32th of its side gets a thousandth of its lines).
    std::vector<std::uint32_t> pool;

    MaterialFrames material_frames;
    // patch p's reflectance and emission at frame f of the range (0-based)
    glm::vec3 reflectance_at(std::size_t p, int f) const {
        const std::int32_t r = material_frames.row_of(p);
        return r < 0 ? reflectance[p] : material_frames.reflectance[std::size_t(f) * material_frames.rows() + std::size_t(r)];
    }
    glm::vec3 emission_at(std::size_t p, int f) const {
        const std::int32_t r = material_frames.row_of(p);
        return r < 0 ? emission[p] : material_frames.emission[std::size_t(f) * material_frames.rows() + std::size_t(r)];
    }

    DeformedPatches deformed;
    // patch p's area at frame f of the range
    float area_at(std::size_t p, int f) const {
        const std::int32_t r = deformed.row_of(p);
        return r < 0 ? area[p] : deformed.area[std::size_t(f) * deformed.rows() + std::size_t(r)];
    }

    std::vector<MeshPatches> meshes;
    Bvh static_bvh;
    std::vector<MotionGroup> groups;
    // the group holding group g's per-frame tables (forward, inverse, frame_boxes): g's own, or its
    // deforming mesh's first group's
    const MotionGroup& tables_of(std::size_t g) const {
        return groups[g].tables < 0 ? groups[g] : groups[std::size_t(groups[g].tables)];
    }
    std::vector<LightSource> lights;  // punctual lights, shot by the first shot only

    // the box every line must meet (the scene at every frame) and the sphere around it
    float box_min[3], box_max[3];
    float centre[3], radius = 0.0f;
    double box_area() const;  // S(box)

    MeshingStats meshing;
    std::size_t patch_count() const { return area.size(); }
};

// Meshes `scene` over `frames`. patch_size <= 0 picks the default (printed by the caller).
// With `solved` (within `frames`) the per-frame tables are cut to those frames (keep_frames): the
// meshing decisions (cuts, line space, lights) stay every frame's, so a part solves its frames as
// the whole does, and a deforming mesh's shapes are made for the solved frames alone.
PatchScene prepare_patch_scene(const Scene& scene, const FrameRange& frames, float patch_size,
                               std::vector<std::string>* warnings = nullptr, const FrameRange* solved = nullptr);

// The default patch size of a scene: about 4000 patches over its surface area, rounded to two
// significant digits. With `times`, skinned and morphed nodes are measured in their poses at
// each of those times: the greatest area, and each triangle's longest edge at its greatest, as a
// deforming mesh is cut; without, as they stand in `scene`.
float default_patch_size(const Scene& scene, const std::vector<float>& times = {});

}  // namespace mflm
