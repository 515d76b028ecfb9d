// radiosity_animation.h — the view-independent radiosity animation a solve makes and every
// camera renders: the patches (their polygons, in world space or their motion group's), the
// groups' world matrices per frame, B per frame, patch and channel, the cameras, and the shared
// vertices for smooth shading. The .radani file (io/radani.h, docs/radani.md) stores it.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace mflm {

constexpr std::uint32_t kNoVertex = 0xffffffffu;

struct AnimationMesh {
    std::string name;
    std::int32_t node = -1;
    std::uint32_t first = 0, count = 0;
    std::int32_t group = -1;
};

struct AnimationPatch {
    float area = 0.0f;
    glm::vec3 normal{0.0f}, reflectance{0.0f}, emission{0.0f};
    std::int32_t group = -1;
    std::uint32_t n_corners = 3;
    glm::vec3 corners[4];
};

// A glTF camera and its world transform (camera to world, 3x4 rows) at every frame; the camera
// looks down its local -Z with +Y up. Perspective (yfov, aspect) or orthographic (xmag, ymag:
// half the view's width and height).
struct AnimationCamera {
    std::string name;         // the name of the node carrying it (node<index> when unnamed)
    std::string camera_name;  // the glTF camera's own name (camera<index> when unnamed)
    std::int32_t node = -1;
    float yfov = 0.8f, aspect = 0.0f, znear = 0.01f, zfar = 0.0f;
    bool orthographic = false;
    float xmag = 0.0f, ymag = 0.0f;
    std::vector<float> world;  // [frame * 12]
};

// Which part of a solve an animation is (PART; mflm merge puts parts back together): the
// options its answers depend on, the whole animation it is a part of, and its chains.
struct SolvePart {
    std::uint64_t options_hash = 0;  // every option the answers depend on but the frames and chains
    std::string options;             // the same, readable (merge names what differs)
    std::int32_t whole_first = 0, whole_last = 0;  // the frames it was meshed over (whole_animation)
    std::uint64_t first_chain = 0, chains = 1;     // its chains first_chain .. + chains - 1
    std::uint64_t chains_total = 1;                // of the whole solve's
    // per solution: the hash of its frame's state (what the engine reads of it): merge shares a
    // solution between parts where one solve would (empty: not known)
    std::vector<std::uint64_t> state_hash;
    bool every_chain() const { return first_chain == 0 && chains == chains_total; }
};

struct RadiosityAnimation {
    // what made it
    std::string scene_name;
    std::uint64_t scene_hash = 0;
    std::uint64_t lines = 0, seed = 0;
    float fps = 24.0f;
    std::int32_t first_frame = 0, last_frame = 0;
    float patch_size = 0.0f;
    bool independent = false;
    std::string mflm_version;

    std::vector<AnimationMesh> meshes;
    std::vector<AnimationPatch> patches;
    // per motion group: its node and its local -> world matrix (3x4 rows) at every frame
    std::vector<std::int32_t> group_nodes;
    std::vector<std::vector<float>> group_forward;  // [group][frame * 12]
    // Frames that are the same frame (a still scene under a moving camera, an object at rest)
    // share one solution: frame_solution[f] is frame index f's, of `solutions` (FSOL); empty:
    // one per frame
    std::vector<std::uint32_t> frame_solution;
    std::uint32_t solutions = 0;
    std::vector<float> radiosity;                   // [solution][patch][rgb]
    std::vector<float> standard_error;              // same layout; empty when not estimated
    // per patch: a surface within the contact gap covers it nowhere (0), all over (1), or in
    // part (2); empty when nothing is covered (CVRD)
    std::vector<std::uint8_t> cover;
    std::uint32_t error_batches = 1;                // independent chains behind the estimate
    // what part of a solve it is (PART; has_part false: written by an mflm that did not say)
    bool has_part = false;
    SolvePart part;
    // a chain part's every chain's radiosity (CHNB), [chain][solution][patch][rgb]: what merge
    // pools (empty when the file holds every chain: radiosity is their mean)
    std::vector<float> chain_radiosity;
    std::vector<AnimationCamera> cameras;              // in node order
    // shared vertices for smooth shading: the distinct corner positions of each mesh node (in
    // the patch's space), and the vertex of every patch corner (4 per patch, kNoVertex unused)
    std::vector<glm::vec3> vertices;
    std::vector<std::uint32_t> corner_vertex;
    // deforming meshes (skins, morph weights; DFRM): deformed_row[p] is patch p's row (-1: it
    // keeps its corners; empty: nothing deforms); deformed_corners [solution][row][3], each
    // triangle's corners at that solution's frames in its group's space
    std::vector<std::int32_t> deformed_row;
    std::vector<glm::vec3> deformed_corners;

    int frame_count() const { return last_frame - first_frame + 1; }
    int solution_count() const { return frame_solution.empty() ? frame_count() : int(solutions); }
    // the solution of frame index f (0-based)
    std::size_t solution_of(int f) const {
        return frame_solution.empty() ? std::size_t(f) : std::size_t(frame_solution[std::size_t(f)]);
    }
    // frame index f's B, [patch][rgb]; its standard error likewise (null when not estimated)
    const float* frame_radiosity(int f) const { return radiosity.data() + solution_of(f) * patches.size() * 3; }
    const float* frame_standard_error(int f) const {
        return standard_error.empty() ? nullptr : standard_error.data() + solution_of(f) * patches.size() * 3;
    }
    // B of frame indices [first, first + count), one block per frame ([frame][patch][rgb])
    std::vector<float> radiosity_of_frames(int first, int count) const {
        std::vector<float> out;
        out.reserve(std::size_t(count) * patches.size() * 3);
        for (int f = first; f < first + count; ++f)
            out.insert(out.end(), frame_radiosity(f), frame_radiosity(f) + patches.size() * 3);
        return out;
    }
    std::size_t deformed_rows() const {
        const int n = solution_count();
        return n > 0 ? deformed_corners.size() / (3 * std::size_t(n)) : 0;
    }

    // Patch p's area at frame index f (a deforming one's from that frame's corners, in its group's
    // space: rigid motion keeps areas).
    float area_at(std::size_t p, int f) const {
        const std::int32_t row = deformed_row.empty() ? -1 : deformed_row[p];
        if (row < 0) return patches[p].area;
        const glm::vec3* c = &deformed_corners[(solution_of(f) * deformed_rows() + std::size_t(row)) * 3];
        const glm::vec3 a = place(patches[p].group, f, c[0]), b = place(patches[p].group, f, c[1]),
                        d = place(patches[p].group, f, c[2]);
        return 0.5f * glm::length(glm::cross(b - a, d - a));
    }

    // Corner c of patch p at frame index f, in its group's space (world space for a static patch).
    glm::vec3 local_corner(std::size_t p, int f, std::uint32_t c) const {
        const std::int32_t row = deformed_row.empty() ? -1 : deformed_row[p];
        return row < 0 ? patches[p].corners[c]
                       : deformed_corners[(solution_of(f) * deformed_rows() + std::size_t(row)) * 3 + c];
    }
    // Corner c of patch p at frame index f, in world space.
    glm::vec3 world_corner(std::size_t p, int f, std::uint32_t c) const {
        const glm::vec3 q = local_corner(p, f, c);
        return patches[p].group >= 0 ? place(patches[p].group, f, q) : q;
    }

    // Point p of motion group g's own space in world space at frame index f.
    glm::vec3 place(int g, int f, glm::vec3 p) const {
        const float* m = &group_forward[std::size_t(g)][std::size_t(f) * 12];
        glm::vec3 q;
        for (int row = 0; row < 3; ++row)
            q[row] = m[4 * row] * p.x + m[4 * row + 1] * p.y + m[4 * row + 2] * p.z + m[4 * row + 3];
        return q;
    }
};

// Fills r.vertices and r.corner_vertex: corners of one mesh node at bit-identical positions share
// a vertex (the mesher computes every grid point once, so neighbouring patches of a surface do).
void index_patch_vertices(RadiosityAnimation& r);

}  // namespace mflm
