// baked_scene.h — a radiosity animation's patches as indexed triangle meshes for other tools and
// the browser: a mesh per mesh node, one vertex where corners of a smooth surface meet and take
// the same average (so no cracks and the renderer's Gouraud shading; a deforming mesh's corners
// also stay together at every frame), the frame's vertex radiance.
#pragma once
#include <array>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "animation/radiosity_animation.h"
#include "render/vertex_radiosity.h"

namespace mflm {

struct BakedMesh {
    std::string name;             // the mesh node's name (mesh<index> when unnamed)
    std::int32_t group = -1;      // its motion group; -1: static, positions in world space
    bool deforming = false;       // its positions change by frame (a skin, morph weights)
    bool world_positions = false; // moving, but its matrix is no translation-rotation-scale: its
                                  // positions are baked in world space at each frame instead
    std::uint32_t first_vertex = 0;      // into the scene's vertex numbering
    std::vector<std::uint32_t> corner;   // per vertex: a patch corner (4 * patch + c) it stands for
    std::vector<std::uint32_t> indices;  // triangles, counter-clockwise seen from the front
};

class BakedScene {
public:
    explicit BakedScene(const RadiosityAnimation& r);

    const std::vector<BakedMesh>& meshes() const { return meshes_; }
    std::size_t vertex_count() const { return vertices_; }
    std::size_t triangle_count() const;

    // Mesh m's vertices at frame index f, in its node's space (world space when static or
    // world_positions).
    void positions(std::size_t m, int f, std::vector<glm::vec3>& out) const;
    // Every vertex's radiance B / pi at frame index f (linear), the meshes' vertices in order.
    void radiance(int f, std::vector<glm::vec3>& out) const;
    // Mesh m's node matrix at frame index f, column-major (glTF's and three.js's order); the
    // identity when static or world_positions.
    std::array<float, 16> node_matrix(std::size_t m, int f) const;
    // The box of every vertex at every frame, world space (made once, on first use).
    void bounds(glm::vec3& lo, glm::vec3& hi) const;

private:
    const RadiosityAnimation& r_;
    VertexRadiosity vertex_;
    std::vector<BakedMesh> meshes_;
    std::size_t vertices_ = 0;
    mutable std::once_flag bounds_once_;
    mutable glm::vec3 lo_{0.0f}, hi_{0.0f};
};

}  // namespace mflm
