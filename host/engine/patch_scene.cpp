// patch_scene.cpp — from Scene to patches: motion groups (nodes whose world transform changes over
// the frames), meshing, BVHs, motion volumes and the bounding sphere of all frames.
#include "engine/patch_scene.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <optional>

#include "engine/contact_refine.h"
#include "engine/deforming_mesh.h"
#include "engine/frame_states.h"
#include "engine/patch_scene_parts.h"
#include "engine/polygon_triangles.h"
#include "util/error.h"

namespace mflm {

MfAffine to_affine(const glm::mat4& m) {
    MfAffine a;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) a.m[4 * r + c] = m[c][r];  // glm is column-major
    return a;
}

namespace {

constexpr std::uint32_t kNoPool = 0xffffffffu;

}  // namespace

float world_area(const glm::mat4& to_world, PatchPolygon poly) {
    for (int c = 0; c < poly.n_corners; ++c)
        poly.corners[std::size_t(c)] = glm::vec3(to_world * glm::vec4(poly.corners[std::size_t(c)], 1.0f));
    return patch_area(poly);
}

namespace {

// true when the node keeps its shape over the frames (its motion from the first frame is a
// rotation and a translation): then its patches' areas hold at every frame
bool rigid_motion(const std::vector<std::vector<glm::mat4>>& world, std::size_t n) {
    const glm::mat3 first_inv = glm::inverse(glm::mat3(world[0][n]));
    for (std::size_t f = 1; f < world.size(); ++f) {
        const glm::mat3 r = glm::mat3(world[f][n]) * first_inv;
        const glm::mat3 rtr = glm::transpose(r) * r;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                if (std::fabs(rtr[a][b] - (a == b ? 1.0f : 0.0f)) > 1e-4f) return false;
    }
    return true;
}

bool same_matrix(const glm::mat4& a, const glm::mat4& b, float scale) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 3; ++r) {
            float tol = c == 3 ? 1e-6f * scale : 1e-6f;
            if (std::fabs(a[c][r] - b[c][r]) > tol) return false;
        }
    return true;
}

}  // namespace

glm::vec3 texture_average(const Texture& tex, const PatchPolygon& poly) {
    constexpr int n = 4;
    glm::vec3 sum(0.0f);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            float a = (float(i) + 0.5f) / n, b = (float(j) + 0.5f) / n;
            glm::vec2 uv;
            if (poly.n_corners == 4) {
                uv = (poly.uv[0] * (1.0f - a) + poly.uv[1] * a) * (1.0f - b) +
                     (poly.uv[3] * (1.0f - a) + poly.uv[2] * a) * b;
            } else {
                if (a + b > 1.0f) {  // fold the square onto the triangle
                    a = 1.0f - a;
                    b = 1.0f - b;
                }
                uv = poly.uv[0] * (1.0f - a - b) + poly.uv[1] * a + poly.uv[2] * b;
            }
            sum += tex.sample(uv.x, uv.y);
        }
    return glm::clamp(sum / float(n * n), glm::vec3(0.0f), glm::vec3(1.0f));
}

namespace {

// The static surfaces as the file gives them (world space, at the first frame), for the contact
// test (contact_refine.h).
Bvh static_surfaces(const Scene& scene, const std::vector<glm::mat4>& world,
                    const std::vector<char>& node_moves) {
    std::vector<MfTriangle> tris;
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        if (scene.nodes[n].mesh < 0 || node_moves[n]) continue;
        for (const auto& prim : scene.meshes[std::size_t(scene.nodes[n].mesh)].primitives)
            for (std::size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
                MfTriangle tri{};
                float* v[3] = {tri.v0, tri.v1, tri.v2};
                for (int j = 0; j < 3; ++j) {
                    const glm::vec3 p(world[n] * glm::vec4(prim.positions[prim.indices[t + std::size_t(j)]], 1.0f));
                    v[j][0] = p.x;
                    v[j][1] = p.y;
                    v[j][2] = p.z;
                }
                tri.patch = 0;
                tris.push_back(tri);
            }
    }
    return build_bvh(tris);
}

// A static mesh's patches and their polygons' grids placed in world space (a mirroring transform
// turns the patches' winding back, as glTF keeps the front side); a flattening transform (a zero
// scale) leaves patches without area, which are dropped and counted.
void place_in_world(std::vector<PatchPolygon>& polys, std::vector<PolygonGrid>& grids,
                    const glm::mat4& to_world, MeshingStats& stats) {
    const bool flip = glm::determinant(glm::mat3(to_world)) < 0.0f;
    for (auto& g : grids) {
        for (int c = 0; c < g.n_corners; ++c)
            g.corners[std::size_t(c)] = glm::vec3(to_world * glm::vec4(g.corners[std::size_t(c)], 1.0f));
        g.mirrored = flip;
    }
    for (auto& poly : polys) {
        for (int c = 0; c < poly.n_corners; ++c)
            poly.corners[std::size_t(c)] = glm::vec3(to_world * glm::vec4(poly.corners[std::size_t(c)], 1.0f));
        if (flip) {
            if (poly.n_corners == 3) std::swap(poly.corners[1], poly.corners[2]);
            else std::swap(poly.corners[1], poly.corners[3]);
        }
    }
    const std::size_t before = polys.size();
    polys.erase(std::remove_if(polys.begin(), polys.end(),
                               [](const PatchPolygon& q) {
                                   const float a = patch_area(q);
                                   return !(a > 0.0f) || !std::isfinite(a);
                               }),
                polys.end());
    stats.dropped_degenerate += before - polys.size();
}

// What one primitive's patches share.
struct PrimitivePatches {
    const Material* mat = nullptr;
    int material = -1;                 // its index
    std::optional<Material> greatest;  // an animated material's greatest (Scene::material_greatest)
    const Texture* texture = nullptr;  // the base colour, when the primitive has its uvs
    int group = -1;                    // motion group, -1 static
    const glm::mat4* to_world = nullptr;  // a moving node's first-frame transform (areas)
};

// Appends the patches of `refined` (both sides for a double-sided material, the back wound the
// other way) to ps, and the triangles of their polygons and their cell tables
// (polygon_triangles.h) to `tris` and `cells`.
void add_patches(PatchScene& ps, const RefinedPolygons& refined, const std::vector<PolygonGrid>& grids,
                 const PrimitivePatches& pp, std::vector<MfTriangle>& tris, std::vector<mf_u32>& cells,
                 AnimatedRows& animated) {
    const auto& polys = refined.polys;
    const int sides = pp.mat->double_sided ? 2 : 1;
    append_hierarchy_triangles(refined, grids, static_cast<std::uint32_t>(ps.area.size()), sides, tris, cells);
    for (int side = 0; side < sides; ++side) {
        // the pieces of one patch, on one side, covered alike, pool their light
        std::vector<std::uint32_t> pool_of(3 * (polys.empty() ? 0 : refined.parent.back() + 1), kNoPool);
        for (std::size_t q = 0; q < polys.size(); ++q) {
            PatchPolygon poly = polys[q];
            const std::uint8_t cv = std::uint8_t((refined.cover[q] >> (2 * side)) & 3);
            ps.cover.push_back(cv);
            std::uint32_t& pool = pool_of[3 * std::size_t(refined.parent[q]) + cv];
            if (pool == kNoPool) pool = static_cast<std::uint32_t>(ps.area.size());
            ps.pool.push_back(pool);
            if (side == 1) {  // the back side is a patch of its own, wound the other way
                if (poly.n_corners == 3) std::swap(poly.corners[1], poly.corners[2]);
                else std::swap(poly.corners[1], poly.corners[3]);
            }
            const auto pid = static_cast<std::uint32_t>(ps.area.size());
            // a moving node's patches lie in its own space: their area is the world's (its
            // transform may scale them: a quantized file's dequantization, a scaled parent),
            // which rigid motion keeps at every frame
            ps.area.push_back(pp.to_world ? world_area(*pp.to_world, poly) : patch_area(poly));
            ps.normal.push_back(patch_normal(poly));
            const glm::vec3 texture = pp.texture ? texture_average(*pp.texture, poly) : glm::vec3(1.0f);
            const Material& m = pp.greatest ? *pp.greatest : *pp.mat;
            ps.reflectance.push_back(pp.texture ? m.reflectance * texture : m.reflectance);
            ps.emission.push_back(m.emission);
            if (pp.greatest) {
                ps.material_frames.patch.push_back(pid);
                animated.material.push_back(pp.material);
                animated.texture.push_back(texture);
            }
            ps.group.push_back(pp.group);
            ps.polygon.push_back(poly);
        }
    }
}

// A moving node's motion group: its hierarchy in its own space, forward and inverse transforms
// and a world box at every frame, and the motion volume over them all.
MotionGroup make_motion_group(const Scene& scene, const FrameRange& frames, std::size_t n,
                              const std::vector<std::vector<glm::mat4>>& world,
                              const std::vector<MfTriangle>& tris, float scale) {
    MotionGroup g;
    g.node = static_cast<int>(n);
    g.bvh = build_bvh(tris);
    Bounds vol;
    for (int f = 0; f < frames.count(); ++f) {
        const glm::mat4& m = world[static_cast<std::size_t>(f)][n];
        const Bounds fb = frame_box(tris, m, scale, scene.path, scene.nodes[n].name, frames.first + f);
        push_frame_tables(g, m, fb);
        vol.grow(fb.lo);
        vol.grow(fb.hi);
    }
    for (int a = 0; a < 3; ++a) {
        g.volume_min[a] = vol.lo[a];
        g.volume_max[a] = vol.hi[a];
    }
    return g;
}

// The box every line must meet, a hair larger than the geometry so no face lies on its
// boundary, and the sphere around it.
void set_line_space(PatchScene& ps, Bounds all, float scale) {
    const glm::vec3 pad = 1e-4f * (all.hi - all.lo) + glm::vec3(1e-5f * scale);
    all.lo -= pad;
    all.hi += pad;
    const glm::vec3 c = 0.5f * (all.lo + all.hi);
    for (int a = 0; a < 3; ++a) {
        ps.box_min[a] = all.lo[a];
        ps.box_max[a] = all.hi[a];
        ps.centre[a] = c[a];
    }
    ps.radius = 0.5f * glm::length(all.hi - all.lo) * 1.001f;
}

// The reflectance and emission of the animated materials' patches at every frame of the range.
void fill_material_frames(const Scene& scene, const FrameRange& frames, const AnimatedRows& animated,
                          PatchScene& ps) {
    MaterialFrames& mf = ps.material_frames;
    if (mf.rows() == 0) return;
    mf.row.assign(ps.patch_count(), -1);
    for (std::size_t r = 0; r < mf.rows(); ++r) mf.row[mf.patch[r]] = std::int32_t(r);
    mf.reflectance.resize(std::size_t(frames.count()) * mf.rows());
    mf.emission.resize(mf.reflectance.size());
    std::vector<Material> at(scene.materials.size());
    std::vector<int> moving;  // the animated materials, found once
    for (std::size_t m = 0; m < at.size(); ++m)
        if (scene.material_animated(int(m))) moving.push_back(int(m));
    for (int f = 0; f < frames.count(); ++f) {
        for (int m : moving) at[std::size_t(m)] = scene.material_at(m, frames.time(frames.first + f));
        for (std::size_t r = 0; r < mf.rows(); ++r) {
            const Material& m = at[std::size_t(animated.material[r])];
            const std::size_t i = std::size_t(f) * mf.rows() + r;
            mf.reflectance[i] = m.reflectance * animated.texture[r];
            mf.emission[i] = m.emission;
        }
    }
}

// The scene's extent at time t (the diagonal of its box), refused when it has no triangles or
// when squares of its lengths would not stay finite in float (areas, the line-plane tests).
float scene_extent(const Scene& scene, float t) {
    Bounds rest;
    measure(scene, t, nullptr, &rest);
    if (rest.empty()) throw InputError(scene.path + ": the scene has no triangles");
    const float scale = glm::length(rest.hi - rest.lo);
    if (!(scale <= 1e18f))
        throw InputError(scene.path + ": the scene's coordinates are too large or not finite "
                         "(extent " + std::to_string(scale) + "); rescale it");
    return scale;
}

// The patch size in node n's own space: a world length, shrunk by the node's largest scale.
float node_patch_size(const Scene& scene, std::size_t n, const glm::mat4& to_world, float patch_size) {
    const glm::mat3 lin(to_world);
    const float node_scale = std::max({glm::length(lin[0]), glm::length(lin[1]), glm::length(lin[2])});
    const float local = node_scale > 0.0f ? patch_size / node_scale : patch_size;
    if (!(local > 0.0f) || !std::isfinite(local))
        throw InputError(scene.path + ": node '" + scene.nodes[n].name + "' has a scale of " +
                         std::to_string(node_scale) + ", too large to mesh");
    return local;
}

// Per node: 1 for a skinned or morphed one whose shape changes over the frames (a group per frame).
std::vector<char> deforming(const Scene& scene, const FrameRange& frames, float scale) {
    std::vector<char> out(scene.nodes.size(), 0);
    std::vector<float> times;
    for (int f = frames.first; f <= frames.last; ++f) times.push_back(frames.time(f));
    for (int n : scene.deforming_nodes(times, scale)) out[std::size_t(n)] = 1;
    return out;
}

// Per node with a mesh: 1 when its world transform changes over the frames, or it deforms.
std::vector<char> moving_nodes(const Scene& scene, const std::vector<std::vector<glm::mat4>>& world,
                               const std::vector<char>& deforms, float scale) {
    std::vector<char> out(deforms);
    for (std::size_t n = 0; n < scene.nodes.size(); ++n)
        for (std::size_t f = 1; f < world.size() && !out[n] && scene.nodes[n].mesh >= 0; ++f)
            out[n] = !same_matrix(world[0][n], world[f][n], scale);
    return out;
}

void warn_about(const Scene& scene, const PatchScene& ps, std::vector<std::string>* warnings) {
    if (!warnings) return;
    if (ps.lights.empty() &&
        std::none_of(ps.emission.begin(), ps.emission.end(),
                     [](glm::vec3 e) { return glm::any(glm::greaterThan(e, glm::vec3(0.0f))); }))
        warnings->push_back(scene.path + ": no surface emits light (no emissiveFactor) and no "
                            "punctual light shines: every frame will be black");
    if (ps.meshing.dropped_degenerate > 0)
        warnings->push_back(scene.path + ": dropped " +
                            std::to_string(ps.meshing.dropped_degenerate) +
                            " zero-area or needle triangles (area under 1e-7 of the longest "
                            "edge squared)");
}

}  // namespace

FrameRange default_frames(const Scene& scene, float fps) {
    FrameRange r;
    r.fps = fps;
    r.first = 0;
    const double last = std::ceil(double(scene.duration()) * double(fps) - 1e-4);
    if (!(last <= double(kMaxFrames)))
        throw InputError(scene.path + ": the animation lasts " + std::to_string(scene.duration()) +
                         " s, over " + std::to_string(kMaxFrames) + " frames at " +
                         std::to_string(fps) + " fps; choose the frames with --frames");
    r.last = static_cast<int>(last);
    if (r.last < 0) r.last = 0;
    return r;
}

double PatchScene::box_area() const {
    double dx = box_max[0] - box_min[0], dy = box_max[1] - box_min[1], dz = box_max[2] - box_min[2];
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

PatchScene prepare_patch_scene(const Scene& file_scene, const FrameRange& frames, float patch_size,
                               std::vector<std::string>* warnings, const FrameRange* solved) {
    // skinned and morphed meshes in their pose at the range's first frame; those whose shape
    // changes over the range are then deforming nodes (deforming_mesh.h)
    std::optional<Scene> posed;
    if (std::any_of(file_scene.nodes.begin(), file_scene.nodes.end(), [&](const Node& n) {
            return file_scene.posed(int(&n - file_scene.nodes.data()));
        }))
        posed = file_scene.posed_at(frames.time(frames.first));
    const Scene& scene = posed ? *posed : file_scene;
    PatchScene ps;
    ps.frames = frames;
    MFLM_CHECK(frames.count() > 0, "frames " << frames.first << "-" << frames.last);
    const int k = frames.count();
    ps.patch_size = patch_size > 0.0f ? patch_size : posed_default_patch_size(file_scene);

    std::vector<std::vector<glm::mat4>> world(static_cast<std::size_t>(k));
    for (int f = 0; f < k; ++f) world[static_cast<std::size_t>(f)] = scene.world_matrices(frames.time(frames.first + f));
    const float scale = scene_extent(scene, frames.time(frames.first));
    const std::vector<char> deforms = posed ? deforming(file_scene, frames, scale) : std::vector<char>(scene.nodes.size(), 0);
    const std::vector<char> node_moves = moving_nodes(scene, world, deforms, scale);
    const Bvh contact_surfaces = static_surfaces(scene, world[0], node_moves);
    const std::vector<MfWideNode> contact_wide = widen_bvh(contact_surfaces);
    const ContactTest contact{&contact_surfaces, &contact_wide, kContactGap * ps.patch_size};
    std::vector<MfTriangle> static_tris;
    std::vector<mf_u32> static_cells;
    AnimatedRows animated;
    DeformedRows deformed;
    Bounds all;
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        const Node& node = scene.nodes[n];
        if (node.mesh < 0) continue;
        const bool moves = node_moves[n] != 0;
        // Meshing happens in the mesh's own space, so the patches are the same whichever frames
        // are solved (a node static over some range and moving over another meshes alike; a
        // skinned or morphed one is meshed in its pose at the range's first frame);
        // static patches are then placed in world space.
        const float local_patch = node_patch_size(scene, n, world[0][n], ps.patch_size);
        if (deforms[n]) {
            add_deforming_node(file_scene, n, frames, solved ? *solved : frames, world, scale, local_patch, ps,
                               animated, deformed, all);
            continue;
        }
        PrimitivePatches pp;
        pp.group = moves ? static_cast<int>(ps.groups.size()) : -1;
        pp.to_world = moves ? &world[0][n] : nullptr;
        if (moves && warnings && !rigid_motion(world, n))
            warnings->push_back(scene.path + ": node '" + node.name +
                                "' changes its scale or shear over the frames: the light on it is "
                                "computed with its areas at frame " + std::to_string(frames.first));
        std::vector<MfTriangle> group_tris;
        std::vector<mf_u32> group_cells;
        MeshPatches mp;
        mp.name = node.name;
        mp.node = static_cast<int>(n);
        mp.first = static_cast<std::uint32_t>(ps.area.size());
        mp.group = pp.group;
        for (const auto& prim : scene.meshes[static_cast<std::size_t>(node.mesh)].primitives) {
            pp.mat = &scene.material(prim.material);
            pp.material = prim.material;
            pp.greatest.reset();
            if (scene.material_animated(prim.material)) pp.greatest = scene.material_greatest(prim.material);
            pp.texture = pp.mat->base_color_texture >= 0 && !prim.texcoords.empty()
                             ? &scene.textures[std::size_t(pp.mat->base_color_texture)]
                             : nullptr;
            std::vector<PatchPolygon> polys;
            std::vector<PolygonGrid> grids;
            try {
                polys = mesh_into_patches(prim.positions, prim.indices, local_patch, &ps.meshing,
                                          pp.texture ? prim.texcoords : std::vector<glm::vec2>{}, &grids);
            } catch (const InputError& e) {
                throw InputError(scene.path + ": node '" + node.name + "': " + e.what());
            }
            if (double(ps.area.size()) + double(polys.size()) * (pp.mat->double_sided ? 2 : 1) >
                kMaxPatches)
                throw InputError(scene.path + ": patch size " + std::to_string(ps.patch_size) +
                                 " cuts the scene into more than " + std::to_string(kMaxPatches) +
                                 " patches; give a larger --patch-size");
            RefinedPolygons refined;
            if (!moves) {
                place_in_world(polys, grids, world[0][n], ps.meshing);
                ContactStats cs;
                refined = refine_contacts(polys, contact, pp.mat->double_sided, kContactLevels, &cs);
                ps.meshing.contact_splits += cs.split;
            } else {
                refined = refine_contacts(polys, ContactTest{}, false, 0);  // as they are
            }
            add_patches(ps, refined, grids, pp, moves ? group_tris : static_tris,
                        moves ? group_cells : static_cells, animated);
        }
        mp.count = static_cast<std::uint32_t>(ps.area.size()) - mp.first;
        if (mp.count == 0) continue;
        ps.meshes.push_back(mp);
        if (moves) {
            ps.groups.push_back(make_motion_group(scene, frames, n, world, group_tris, scale));
            ps.groups.back().bvh.cells = std::move(group_cells);
            all.grow(glm::vec3(ps.groups.back().volume_min[0], ps.groups.back().volume_min[1],
                               ps.groups.back().volume_min[2]));
            all.grow(glm::vec3(ps.groups.back().volume_max[0], ps.groups.back().volume_max[1],
                               ps.groups.back().volume_max[2]));
        }
    }
    for (const auto& t : static_tris)
        for (const float* v : {t.v0, t.v1, t.v2}) all.grow(glm::vec3(v[0], v[1], v[2]));
    if (ps.area.empty()) throw InputError(scene.path + ": the scene has no surface with area");
    ps.static_bvh = build_bvh(static_tris);
    ps.static_bvh.cells = std::move(static_cells);
    set_line_space(ps, all, scale);
    std::vector<float> times;
    for (int f = 0; f < k; ++f) times.push_back(frames.time(frames.first + f));
    ps.lights = place_lights(scene, times, world, ps.radius);
    fill_material_frames(scene, frames, animated, ps);
    finish_deformed(deformed, ps);
    if (solved) keep_frames(ps, *solved, /*deformed_kept=*/true);
    warn_about(scene, ps, warnings);
    return ps;
}

}  // namespace mflm
