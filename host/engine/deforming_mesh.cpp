// deforming_mesh.cpp — deforming nodes as one motion group per frame sharing their patches, each
// frame's group holding the file's triangles at that frame (deforming_mesh.h).
#include "engine/deforming_mesh.h"

#include <algorithm>
#include <cmath>

#include "engine/contact_refine.h"
#include "engine/polygon_triangles.h"
#include "meshing/triangle_grid.h"
#include "util/error.h"

namespace mflm {
namespace {

// The group of node n at frame f of the range: that frame's triangles in the node's space and
// their grid records, its transform at every frame (only frame f's is used) and its world box
// at frame f alone.
MotionGroup frame_group(const Scene& scene, std::size_t n, int f, int first_frame,
                        const std::vector<std::vector<glm::mat4>>& world, const std::vector<MfTriangle>& tris,
                        std::vector<mf_u32> cells, float scale) {
    MotionGroup g;
    g.node = int(n);
    g.only_frame = f;
    g.bvh = build_bvh(tris);
    g.bvh.cells = std::move(cells);
    const Bounds box = frame_box(tris, world[std::size_t(f)][n], scale, scene.path, scene.nodes[n].name, first_frame + f);
    for (std::size_t ff = 0; ff < world.size(); ++ff) {
        g.forward.push_back(to_affine(world[ff][n]));
        g.inverse.push_back(to_affine(glm::inverse(world[ff][n])));
        const bool own = int(ff) == f;  // other frames: an empty box, never met
        for (int a = 0; a < 3; ++a) g.frame_boxes.push_back(own ? box.lo[a] : FLT_MAX);
        for (int a = 0; a < 3; ++a) g.frame_boxes.push_back(own ? box.hi[a] : -FLT_MAX);
    }
    for (int a = 0; a < 3; ++a) {
        g.volume_min[a] = box.lo[a];
        g.volume_max[a] = box.hi[a];
    }
    return g;
}

// Per patch of `grid` (grid_triangles'), how many cuts its file triangle's side has: a triangle's
// patches are a run of the grid, c x c of them for c cuts.
std::vector<std::uint32_t> triangle_cuts(const std::vector<GridPatch>& grid) {
    std::vector<std::uint32_t> cuts(grid.size());
    for (std::size_t q = 0; q < grid.size();) {
        std::size_t e = q + 1;
        while (e < grid.size() && grid[e].triangle == grid[q].triangle) ++e;
        const auto per_side = std::uint32_t(std::lround(std::sqrt(double(e - q))));
        MFLM_CHECK(std::size_t(per_side) * per_side == e - q, e - q << " patches in a triangle's grid");
        std::fill(cuts.begin() + std::ptrdiff_t(q), cuts.begin() + std::ptrdiff_t(e), per_side);
        q = e;
    }
    return cuts;
}

// Each file triangle of `grid` at every frame (its pose), as a triangle grid of its patches (the
// first patch of side s: first + s * grid.size() + its run's start; the back wound the other
// way), appended to that frame's triangles and grid records; triangles cut past
// MF_GRID_CUTS_MAX are left to their patches' own triangles.
void append_triangle_grids(const std::vector<GridPatch>& grid, const std::vector<std::uint32_t>& cuts,
                           const std::vector<std::vector<glm::vec3>>& pose, const std::vector<std::uint32_t>& indices,
                           std::uint32_t first, int sides, std::vector<std::vector<MfTriangle>>& tris,
                           std::vector<std::vector<mf_u32>>& cells) {
    for (std::size_t q = 0; q < grid.size(); q += std::size_t(cuts[q]) * cuts[q]) {
        if (cuts[q] > MF_GRID_CUTS_MAX) continue;
        const std::size_t t = 3 * std::size_t(grid[q].triangle);
        for (int side = 0; side < sides; ++side)
            for (std::size_t f = 0; f < pose.size(); ++f) {
                PolygonGrid g;
                g.corners = {pose[f][indices[t]], pose[f][indices[t + 1]], pose[f][indices[t + 2]]};
                g.n_corners = 3;
                g.nu = g.nv = int(cuts[q]);
                g.count = cuts[q] * cuts[q];
                append_grid(g, first + std::uint32_t(std::size_t(side) * grid.size() + q), side == 1, MF_NO_CELLS,
                            tris[f], cells[f]);
            }
    }
}

}  // namespace

void add_deforming_node(const Scene& scene, std::size_t n, const FrameRange& frames,
                        const std::vector<std::vector<glm::mat4>>& world, float scale, float local_patch,
                        PatchScene& ps, AnimatedRows& animated, DeformedRows& rows, Bounds& all) {
    const Node& node = scene.nodes[n];
    const Mesh& mesh = scene.meshes[std::size_t(node.mesh)];
    const std::size_t k = std::size_t(frames.count());
    MeshPatches mp;
    mp.name = node.name;
    mp.node = int(n);
    mp.first = static_cast<std::uint32_t>(ps.area.size());
    mp.group = int(ps.groups.size());
    rows.corners.resize(k);
    rows.area.resize(k);
    std::vector<std::vector<MfTriangle>> tris(k);
    std::vector<std::vector<mf_u32>> cells(k);
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
        const Primitive& prim = mesh.primitives[pi];
        const Material& mat = scene.material(prim.material);
        const bool animated_material = scene.material_animated(prim.material);
        const Material shown = animated_material ? scene.material_greatest(prim.material) : mat;
        const Texture* texture = mat.base_color_texture >= 0 && !prim.texcoords.empty()
                                     ? &scene.textures[std::size_t(mat.base_color_texture)]
                                     : nullptr;
        std::vector<std::vector<glm::vec3>> pose(k);
        for (std::size_t f = 0; f < k; ++f) pose[f] = scene.posed_positions(int(n), pi, frames.time(frames.first + int(f)));
        std::vector<GridPatch> grid;
        try {
            grid = grid_triangles(pose, prim.indices, local_patch, &ps.meshing);
        } catch (const InputError& e) {
            throw InputError(scene.path + ": node '" + node.name + "': " + e.what());
        }
        const std::vector<glm::vec2> none;
        const std::vector<glm::vec2>& uvs = texture ? prim.texcoords : none;
        // the file's triangles go in the hierarchy, each a grid of its patches, unless cut past
        // what a grid record holds (its patches' own triangles then)
        const std::vector<std::uint32_t> cuts = triangle_cuts(grid);
        const auto prim_first = static_cast<std::uint32_t>(ps.area.size());
        if (double(ps.area.size()) + double(grid.size()) * (mat.double_sided ? 2 : 1) > kMaxPatches)
            throw InputError(scene.path + ": patch size " + std::to_string(ps.patch_size) + " cuts the scene into more than " +
                             std::to_string(kMaxPatches) + " patches; give a larger --patch-size");
        for (int side = 0; side < (mat.double_sided ? 2 : 1); ++side)
            for (const GridPatch& gp : grid) {
                const auto pid = static_cast<std::uint32_t>(ps.area.size());
                auto polygon_at = [&](std::size_t f) {
                    PatchPolygon p = grid_polygon(gp, pose[f], prim.indices, f == 0 ? uvs : none);  // (uvs: frame 0's average)
                    if (side == 1) {  // the back side, wound the other way
                        std::swap(p.corners[1], p.corners[2]);
                        std::swap(p.uv[1], p.uv[2]);
                    }
                    return p;
                };
                const PatchPolygon first = polygon_at(0);
                const glm::vec3 tex = texture ? texture_average(*texture, first) : glm::vec3(1.0f);
                ps.area.push_back(0.0f);  // its greatest over the frames, below
                ps.normal.push_back(patch_normal(first));
                ps.reflectance.push_back(texture ? shown.reflectance * tex : shown.reflectance);
                ps.emission.push_back(shown.emission);
                ps.group.push_back(mp.group);
                ps.polygon.push_back(first);
                ps.cover.push_back(kOpen);
                ps.pool.push_back(pid);
                if (animated_material) {
                    ps.material_frames.patch.push_back(pid);
                    animated.material.push_back(prim.material);
                    animated.texture.push_back(tex);
                }
                ps.deformed.patch.push_back(pid);
                for (std::size_t f = 0; f < k; ++f) {
                    const PatchPolygon p = f == 0 ? first : polygon_at(f);
                    rows.corners[f].insert(rows.corners[f].end(), p.corners.begin(), p.corners.begin() + 3);
                    const float a = world_area(world[f][n], p);
                    rows.area[f].push_back(std::isfinite(a) ? a : 0.0f);
                    ps.area.back() = std::max(ps.area.back(), rows.area[f].back());
                    if (cuts[std::size_t(pid - prim_first) % grid.size()] > MF_GRID_CUTS_MAX)
                        tris[f].push_back(patch_triangle(p, 0, 1, 2, pid));
                }
            }
        append_triangle_grids(grid, cuts, pose, prim.indices, prim_first, mat.double_sided ? 2 : 1, tris, cells);
    }
    mp.count = static_cast<std::uint32_t>(ps.area.size()) - mp.first;
    if (mp.count == 0) return;
    ps.meshes.push_back(mp);
    for (std::size_t f = 0; f < k; ++f) {
        ps.groups.push_back(frame_group(scene, n, int(f), frames.first, world, tris[f], std::move(cells[f]), scale));
        const MotionGroup& g = ps.groups.back();
        all.grow(glm::vec3(g.volume_min[0], g.volume_min[1], g.volume_min[2]));
        all.grow(glm::vec3(g.volume_max[0], g.volume_max[1], g.volume_max[2]));
    }
}

void finish_deformed(const DeformedRows& rows, PatchScene& ps) {
    DeformedPatches& d = ps.deformed;
    if (d.rows() == 0) return;
    d.row.assign(ps.patch_count(), -1);
    for (std::size_t r = 0; r < d.rows(); ++r) d.row[d.patch[r]] = std::int32_t(r);
    d.corners.clear();
    d.area.clear();
    for (std::size_t f = 0; f < rows.corners.size(); ++f) {
        d.corners.insert(d.corners.end(), rows.corners[f].begin(), rows.corners[f].end());
        d.area.insert(d.area.end(), rows.area[f].begin(), rows.area[f].end());
    }
}

}  // namespace mflm
