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
// their grid records, its motion volume the frame's world box `box` alone (its per-frame tables
// are its node's first group's: MotionGroup::tables).
MotionGroup frame_group(std::size_t n, int f, const std::vector<MfTriangle>& tris, std::vector<mf_u32> cells,
                        const Bounds& box) {
    MotionGroup g;
    g.node = int(n);
    g.only_frame = f;
    g.bvh = build_bvh(tris);
    g.bvh.cells = std::move(cells);
    for (int a = 0; a < 3; ++a) {
        g.volume_min[a] = box.lo[a];
        g.volume_max[a] = box.hi[a];
    }
    return g;
}

// Per patch of `grid` (grid_triangles'), how many cuts its file triangle's side has: a triangle's
// patches are a run of the grid, c x c of them for c cuts; a banded triangle's are no grid
// (MF_GRID_CUTS_MAX + 1: its patches' own triangles go in the hierarchy).
std::vector<std::uint32_t> triangle_cuts(const std::vector<GridPatch>& grid) {
    std::vector<std::uint32_t> cuts(grid.size());
    for (std::size_t q = 0; q < grid.size();) {
        std::size_t e = q + 1;
        while (e < grid.size() && grid[e].triangle == grid[q].triangle) ++e;
        auto per_side = std::uint32_t(std::lround(std::sqrt(double(e - q))));
        if (grid[q].banded) per_side = MF_GRID_CUTS_MAX + 1u;
        else MFLM_CHECK(std::size_t(per_side) * per_side == e - q, e - q << " patches in a triangle's grid");
        std::fill(cuts.begin() + std::ptrdiff_t(q), cuts.begin() + std::ptrdiff_t(e), per_side);
        q = e;
    }
    return cuts;
}

// Each file triangle of `grid` in `pose` (a frame's), as a triangle grid of its patches (the
// first patch of side s: first + s * grid.size() + its run's start; the back wound the other
// way), appended to the frame's triangles and grid records; triangles cut past
// MF_GRID_CUTS_MAX, and banded ones, are left to their patches' own triangles.
void append_triangle_grids(const std::vector<GridPatch>& grid, const std::vector<std::uint32_t>& cuts,
                           const std::vector<glm::vec3>& pose, const std::vector<std::uint32_t>& indices,
                           std::uint32_t first, int sides, std::vector<MfTriangle>& tris, std::vector<mf_u32>& cells) {
    for (std::size_t q = 0, e = 0; q < grid.size(); q = e) {
        for (e = q + 1; e < grid.size() && grid[e].triangle == grid[q].triangle;) ++e;  // (its run)
        if (cuts[q] > MF_GRID_CUTS_MAX) continue;
        const std::size_t t = 3 * std::size_t(grid[q].triangle);
        for (int side = 0; side < sides; ++side) {
            PolygonGrid g;
            g.corners = {pose[indices[t]], pose[indices[t + 1]], pose[indices[t + 2]]};
            g.n_corners = 3;
            g.nu = g.nv = int(cuts[q]);
            g.count = cuts[q] * cuts[q];
            append_grid(g, first + std::uint32_t(std::size_t(side) * grid.size() + q), side == 1, MF_NO_CELLS, tris,
                        cells);
        }
    }
}

// Patch `gp`'s polygon in `pose`; side 1, the back, wound the other way.
PatchPolygon side_polygon(const GridPatch& gp, const std::vector<glm::vec3>& pose,
                          const std::vector<std::uint32_t>& indices, const std::vector<glm::vec2>& uvs, int side) {
    PatchPolygon p = grid_polygon(gp, pose, indices, uvs);
    if (side == 1) {
        std::swap(p.corners[1], p.corners[2]);
        std::swap(p.uv[1], p.uv[2]);
    }
    return p;
}

// What a deforming node's meshing gathers frame by frame: the kept frames' triangles and grid
// records (their groups' shapes), every frame's world box before its widening (the line space
// holds every frame's); a frame not kept has its shape made in `scratch` for its box alone.
struct FrameShapes {
    std::vector<std::vector<MfTriangle>> tris;  // [kept frame]
    std::vector<std::vector<mf_u32>> cells;
    std::vector<Bounds> box;                    // [frame of the range]
    std::vector<MfTriangle> scratch;
    std::vector<mf_u32> scratch_cells;
};

// One primitive's patches in a deforming node: their grid (patches from `first`, `sides` of
// each), each patch's file triangle's cuts, the primitive's indices.
struct PrimitiveGrid {
    const std::vector<GridPatch>& grid;
    const std::vector<std::uint32_t>& cuts;
    const std::vector<std::uint32_t>& indices;
    std::uint32_t first;
    int sides;
};

// A primitive's patches at a frame, in `pose` (its vertices then) and under `to_world`: their
// greatest areas grown, the frame's box grown by their shape, and at a kept frame (kf >= 0)
// their corners, areas and shape kept.
void add_primitive_frame(const PrimitiveGrid& pg, const std::vector<glm::vec3>& pose, const glm::mat4& to_world,
                         int kf, PatchScene& ps, DeformedRows& rows, FrameShapes& shapes, Bounds& box) {
    const std::vector<GridPatch>& grid = pg.grid;
    std::vector<MfTriangle>& tris = kf >= 0 ? shapes.tris[std::size_t(kf)] : shapes.scratch;
    std::vector<mf_u32>& cells = kf >= 0 ? shapes.cells[std::size_t(kf)] : shapes.scratch_cells;
    const std::size_t from = kf >= 0 ? tris.size() : 0;
    if (kf < 0) {
        tris.clear();
        cells.clear();
    }
    const std::vector<glm::vec2> none;
    for (int side = 0; side < pg.sides; ++side)
        for (std::size_t q = 0; q < grid.size(); ++q) {
            const auto pid = pg.first + std::uint32_t(std::size_t(side) * grid.size() + q);
            const PatchPolygon p = side_polygon(grid[q], pose, pg.indices, none, side);
            float a = world_area(to_world, p);
            a = std::isfinite(a) ? a : 0.0f;
            ps.area[pid] = std::max(ps.area[pid], a);
            if (kf >= 0) {
                rows.corners[std::size_t(kf)].insert(rows.corners[std::size_t(kf)].end(), p.corners.begin(),
                                                     p.corners.begin() + 3);
                rows.area[std::size_t(kf)].push_back(a);
            }
            if (pg.cuts[q] > MF_GRID_CUTS_MAX) tris.push_back(patch_triangle(p, 0, 1, 2, pid));
        }
    append_triangle_grids(grid, pg.cuts, pose, pg.indices, pg.first, pg.sides, tris, cells);
    grow_world_box(box, tris.data() + from, tris.data() + tris.size(), to_world);
}

}  // namespace

void add_deforming_node(const Scene& scene, std::size_t n, const FrameRange& frames, const FrameRange& kept,
                        const std::vector<std::vector<glm::mat4>>& world, float scale, float local_patch,
                        PatchScene& ps, AnimatedRows& animated, DeformedRows& rows, Bounds& all) {
    const Node& node = scene.nodes[n];
    const Mesh& mesh = scene.meshes[std::size_t(node.mesh)];
    const int k = frames.count(), k0 = kept.first - frames.first, kk = kept.count();
    MFLM_CHECK(k0 >= 0 && kept.last <= frames.last && kk > 0, "frames " << kept.first << "-" << kept.last);
    auto kept_index = [&](int f) { return f >= k0 && f < k0 + kk ? f - k0 : -1; };  // (-1: not kept)
    MeshPatches mp;
    mp.name = node.name;
    mp.node = int(n);
    mp.first = static_cast<std::uint32_t>(ps.area.size());
    mp.group = int(ps.groups.size());
    rows.corners.resize(std::size_t(kk));
    rows.area.resize(std::size_t(kk));
    FrameShapes shapes;
    shapes.tris.resize(std::size_t(kk));
    shapes.cells.resize(std::size_t(kk));
    shapes.box.resize(std::size_t(k));
    for (std::size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
        const Primitive& prim = mesh.primitives[pi];
        const Material& mat = scene.material(prim.material);
        const bool animated_material = scene.material_animated(prim.material);
        const Material shown = animated_material ? scene.material_greatest(prim.material) : mat;
        const Texture* texture = mat.base_color_texture >= 0 && !prim.texcoords.empty()
                                     ? &scene.textures[std::size_t(mat.base_color_texture)]
                                     : nullptr;
        // the poses one frame at a time (a long animation's are never held together): the cuts
        // from every frame's, then the patches from the first frame's, then frame by frame
        auto pose_at = [&](int f) { return scene.posed_positions(int(n), pi, frames.time(frames.first + f)); };
        const std::vector<glm::vec3> first_pose = pose_at(0);
        std::vector<GridPatch> grid;
        try {
            TriangleExtents extents(prim.indices);
            extents.add_pose(first_pose);
            for (int f = 1; f < k; ++f) extents.add_pose(pose_at(f));
            grid = grid_triangles(extents, local_patch, &ps.meshing);
        } catch (const InputError& e) {
            throw InputError(scene.path + ": node '" + node.name + "': " + e.what());
        }
        // the file's triangles go in the hierarchy, each a grid of its patches, unless banded or
        // cut past what a grid record holds (its patches' own triangles then)
        const std::vector<std::uint32_t> cuts = triangle_cuts(grid);
        const auto prim_first = static_cast<std::uint32_t>(ps.area.size());
        const int sides = mat.double_sided ? 2 : 1;
        if (double(ps.area.size()) + double(grid.size()) * sides > kMaxPatches)
            throw InputError(scene.path + ": patch size " + std::to_string(ps.patch_size) + " cuts the scene into more than " +
                             std::to_string(kMaxPatches) + " patches; give a larger --patch-size");
        const std::vector<glm::vec2> none;
        const std::vector<glm::vec2>& uvs = texture ? prim.texcoords : none;
        for (int side = 0; side < sides; ++side)
            for (const GridPatch& gp : grid) {
                const auto pid = static_cast<std::uint32_t>(ps.area.size());
                const PatchPolygon first = side_polygon(gp, first_pose, prim.indices, uvs, side);  // (uvs: frame 0's average)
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
            }
        const PrimitiveGrid pg{grid, cuts, prim.indices, prim_first, sides};
        for (int f = 0; f < k; ++f)
            add_primitive_frame(pg, f == 0 ? first_pose : pose_at(f), world[std::size_t(f)][n], kept_index(f), ps, rows,
                                shapes, shapes.box[std::size_t(f)]);
    }
    mp.count = static_cast<std::uint32_t>(ps.area.size()) - mp.first;
    if (mp.count == 0) return;
    ps.meshes.push_back(mp);
    // every frame's box joins the line space; the kept frames' shapes are groups, each met at its
    // frame alone, the first holding the node's transforms and every frame's box for them all
    std::vector<Bounds> box(static_cast<std::size_t>(k));
    for (int f = 0; f < k; ++f) {
        check_invertible(world[std::size_t(f)][n], scene.path, node.name, frames.first + f);
        box[std::size_t(f)] = widen_frame_box(shapes.box[std::size_t(f)], scale);
        all.grow(box[std::size_t(f)].lo);
        all.grow(box[std::size_t(f)].hi);
    }
    const int first_group = int(ps.groups.size());
    for (int kf = 0; kf < kk; ++kf) {
        ps.groups.push_back(frame_group(n, k0 + kf, shapes.tris[std::size_t(kf)], std::move(shapes.cells[std::size_t(kf)]),
                                        box[std::size_t(k0 + kf)]));
        if (kf > 0) ps.groups.back().tables = first_group;
    }
    MotionGroup& holder = ps.groups[std::size_t(first_group)];
    for (int f = 0; f < k; ++f) push_frame_tables(holder, world[std::size_t(f)][n], box[std::size_t(f)]);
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
