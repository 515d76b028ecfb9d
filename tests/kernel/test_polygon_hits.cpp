// test_polygon_hits.cpp — hierarchies over polygons, not patches: a hit's place in its polygon
// gives the patch a hierarchy of the patches' own triangles gives, on grids of every kind (cut
// by the contact refinement, trapezoids, triangles, mirrored, double-sided, moving), and the
// kernels find the same hits as the reference on them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>

#include "engine/line_batch.h"
#include "scene/gltf_scene.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

// A room whose polygons are cut into grids of every kind the hierarchies know.
GScene grid_kinds_room() {
    GScene s;
    s.materials.push_back({"wall", glm::vec3(0.6f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"lamp", glm::vec3(0.5f), glm::vec3(4.0f), 1.0f, false});
    s.materials.push_back({"panel", glm::vec3(0.5f, 0.4f, 0.3f), glm::vec3(0.0f), 1.0f, true});
    GMesh room;
    room.name = "room";
    room.box(glm::vec3(0.0f), glm::vec3(6.0f, 5.0f, 3.0f), true);
    s.meshes.push_back(room);
    GMesh things;  // boxes on the floor and against a wall: the contact refinement cuts those grids
    things.name = "things";
    things.box({1.0f, 1.0f, 0.0f}, {2.3f, 1.7f, 0.8f});
    things.box({0.0f, 3.0f, 0.5f}, {0.4f, 4.1f, 1.9f});
    // a trapezoid and a big triangle on the far wall's side, facing into the room
    things.quad_facing({5.9f, 0.5f, 0.3f}, {5.9f, 4.5f, 0.3f}, {5.9f, 3.5f, 2.6f}, {5.9f, 1.2f, 2.6f}, {3.0f, 2.5f, 1.5f});
    things.quad_facing({1.0f, 4.9f, 0.2f}, {4.0f, 4.9f, 0.4f}, {3.0f, 4.9f, 2.5f}, {1.5f, 4.9f, 2.2f}, {3.0f, 2.5f, 1.5f});
    things.triangle({2.0f, 0.1f, 0.2f}, {3.0f, 0.1f, 2.8f}, {5.0f, 0.1f, 0.2f});
    things.box({3.0f, 0.12f, 0.5f}, {3.6f, 0.5f, 1.2f});  // just in front of part of the triangle
    // slivers under the ceiling, their sharpest corner (1.4 degrees) first or third
    for (int k = 0; k < 2; ++k) {
        const float y = 1.0f + 1.5f * float(k), z = 2.9f;
        const glm::vec3 q[4] = {{1.0f, y, z}, {5.0f, y + 0.05f, z}, {5.2f, y + 0.12f, z}, {4.0f, y + 0.11f, z}};
        if (k == 0) things.quad_facing(q[0], q[1], q[2], q[3], {3.0f, 2.5f, 0.0f});
        else things.quad_facing(q[2], q[3], q[0], q[1], {3.0f, 2.5f, 0.0f});
    }
    // a needle across the room (5.6 long, 0.2 wide, facing up): cut into 16 bands, not a grid
    things.triangle({0.2f, 4.5f, 1.5f}, {5.8f, 4.4f, 1.5f}, {5.8f, 4.6f, 1.5f});
    s.meshes.push_back(things);
    GMesh lamp;
    lamp.name = "lamp";
    lamp.material = 1;
    lamp.quad({2.5f, 2.0f, 2.99f}, {2.5f, 3.0f, 2.99f}, {3.5f, 3.0f, 2.99f}, {3.5f, 2.0f, 2.99f});
    s.meshes.push_back(lamp);
    GMesh panel;  // double-sided, in the middle of the room
    panel.name = "panel";
    panel.material = 2;
    panel.quad({3.0f, 1.0f, 0.3f}, {3.0f, 3.0f, 0.3f}, {3.0f, 3.0f, 2.0f}, {3.0f, 1.0f, 2.0f});
    s.meshes.push_back(panel);
    GMesh mirrored;  // x mirrored: its patches' corners run the other way
    mirrored.name = "mirrored";
    mirrored.scale = glm::vec3(-1.0f, 1.0f, 1.0f);
    mirrored.translation = glm::vec3(5.0f, 0.0f, 0.0f);
    // (a shelf just over the first box's top, facing down onto part of it: cut)
    mirrored.quad_facing({3.0f, 0.5f, 0.81f}, {4.5f, 0.5f, 0.81f}, {4.5f, 1.5f, 0.81f}, {3.0f, 1.4f, 0.81f}, {3.75f, 1.0f, 0.0f});
    mirrored.triangle({0.5f, 4.0f, 1.0f}, {2.5f, 4.0f, 1.0f}, {1.0f, 4.0f, 2.5f});
    mirrored.box({0.6f, 2.0f, 0.0f}, {1.4f, 2.6f, 0.5f});
    s.meshes.push_back(mirrored);
    GMesh mover;  // a moving trapezoid: a motion group's hierarchy
    mover.name = "mover";
    mover.material = 2;
    mover.quad({4.0f, 3.5f, 1.0f}, {5.0f, 3.6f, 1.0f}, {4.8f, 4.4f, 1.0f}, {4.1f, 4.3f, 1.0f});
    mover.key_times = {0.0f, 0.25f};
    mover.key_translations = {glm::vec3(0.0f), glm::vec3(-1.0f, -0.5f, 0.3f)};
    s.meshes.push_back(mover);
    return s;
}

// The patches' own triangles of group `group` (-1: static), as the hierarchies held them before.
Bvh patch_hierarchy(const PatchScene& ps, int group) {
    std::vector<MfTriangle> tris;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        if (ps.group[p] != group) continue;
        const PatchPolygon& q = ps.polygon[p];
        MfTriangle t{};
        auto add = [&](int a, int b, int c) {
            for (int j = 0; j < 3; ++j) {
                t.v0[j] = q.corners[std::size_t(a)][j];
                t.v1[j] = q.corners[std::size_t(b)][j];
                t.v2[j] = q.corners[std::size_t(c)][j];
            }
            t.patch = std::uint32_t(p);
            tris.push_back(t);
        };
        add(0, 1, 2);
        if (q.n_corners == 4) add(0, 2, 3);
    }
    return build_bvh(tris);
}

// Whether point x lies in patch polygon q, or within tol of it (in its plane's projection).
bool in_patch(const PatchPolygon& q, glm::vec3 x, float tol) {
    const glm::vec3 n = patch_normal(q);
    for (int k = 0; k < q.n_corners; ++k) {
        const glm::vec3 a = q.corners[std::size_t(k)], b = q.corners[std::size_t((k + 1) % q.n_corners)];
        const glm::vec3 inward = glm::normalize(glm::cross(n, b - a));
        if (glm::dot(x - a, inward) < -tol) return false;
    }
    return true;
}

std::vector<std::uint32_t> sorted_patches(std::vector<MfHit> h) {
    std::vector<std::uint32_t> v;
    for (const MfHit& x : h) v.push_back(x.patch_side);
    std::sort(v.begin(), v.end());
    return v;
}

const float kPatch = 0.35f;

}  // namespace

TEST(PolygonHits, TheHierarchiesHoldPolygonsOfEveryGridKind) {
    PatchScene ps = prepared(grid_kinds_room(), "poly_kinds.gltf", kPatch);
    std::map<std::string, int> seen;
    auto count = [&](const Bvh& b) {
        for (const MfTriangle& t : b.triangles) {
            if ((t.patch & MF_GRID_BIT) == 0u) {
                ++seen["patch"];
                continue;
            }
            const std::uint32_t* rec = &b.cells[t.patch & ~MF_GRID_BIT];  // patch, grid, shape, cells
            const std::uint32_t kind = (rec[1] >> 28) & 3u;
            if (kind == MF_GRID_TRIANGLE) ++seen["triangle grid"];
            else ++seen[rec[2] != 0u || rec[3] != 0u ? "trapezoid" : "parallelogram"];
            if (rec[4] != MF_NO_CELLS) ++seen[(b.cells[rec[4] - 1] & MF_CELLS_MIRRORED) ? "cut, mirrored" : "cut"];
            if (rec[1] & MF_GRID_SWAP) ++seen["wound back"];
        }
    };
    count(ps.static_bvh);
    ASSERT_EQ(ps.groups.size(), 1u);
    count(ps.groups[0].bvh);
    for (const char* k : {"triangle grid", "trapezoid", "parallelogram", "cut", "cut, mirrored", "wound back"})
        EXPECT_GT(seen[k], 0) << k;
    // far fewer triangles than the patches' own
    EXPECT_LT(ps.static_bvh.triangles.size() * 4, patch_hierarchy(ps, -1).triangles.size());
}

TEST(PolygonHits, AHitsPlaceInItsPolygonGivesThePatchOfThePatchTriangles) {
    PatchScene ps = prepared(grid_kinds_room(), "poly_place.gltf", kPatch);
    const Bvh patches = patch_hierarchy(ps, -1), moving = patch_hierarchy(ps, 0);
    MfLineParams prm = line_params(ps, 7);
    const std::uint32_t n = 40000;
    std::size_t hits = 0, differ = 0, outside = 0;
    std::vector<MfHit> got, want;
    for (std::uint32_t i = 0; i < n; ++i) {
        const MfLine line = mf_global_line(&prm, i);
        for (int g = -1; g < 1; ++g) {
            float o[3] = {line.o[0], line.o[1], line.o[2]}, d[3] = {line.d[0], line.d[1], line.d[2]};
            if (g >= 0) {  // the moving trapezoid at its last frame
                const MfAffine& inv = ps.groups[0].inverse.back();
                mf_apply_affine(&inv, line.o, 1.0f, o);
                mf_apply_affine(&inv, line.d, 0.0f, d);
            }
            got.clear();
            want.clear();
            reference_all_hits(g < 0 ? ps.static_bvh : ps.groups[0].bvh, o, d, got);
            reference_all_hits(g < 0 ? patches : moving, o, d, want);
            hits += got.size();
            differ += sorted_patches(got) != sorted_patches(want);
            ASSERT_EQ(got.size(), want.size()) << "line " << i;  // no crack, no double count
            for (const MfHit& h : got) {
                const glm::vec3 x = glm::vec3(o[0], o[1], o[2]) + h.t * glm::vec3(d[0], d[1], d[2]);
                outside += !in_patch(ps.polygon[h.patch_side & MF_PATCH_MASK], x, 1e-4f * kPatch);
            }
        }
    }
    std::printf("%zu hits; %zu of %u lines differ from the patch triangles' on some patch\n", hits, differ, n);
    EXPECT_GT(hits, std::size_t(n));
    EXPECT_EQ(outside, 0u) << "hits placed on a patch they are not on";
    // the patches' triangles and the polygons' cells part only on patch edges, to rounding
    EXPECT_LE(differ, n / 10000) << differ << " of " << n << " lines";
}

TEST(PolygonHits, KernelsFindTheReferencesHitsOnPolygonGrids) {
    ClContext& cl = test_cl();
    PatchScene ps = prepared(grid_kinds_room(), "poly_kernels.gltf", kPatch);
    const int frames = ps.state_count();
    for (std::uint32_t side : {0u, 40u}) {
        LineBatcher batcher(cl, ps, 5, 0, frames, side);
        BatchHits bh;
        StageTimes times;
        const std::uint32_t n = 20000;
        batcher.run(0, n, bh, times);
        MfLineParams prm = line_params(ps, 5, side);
        std::vector<MfHit> ref;
        for (std::uint32_t i = 0; i < n; ++i) {
            const MfLine line = mf_line(&prm, i);
            ref.clear();
            reference_all_hits(ps.static_bvh, line.o, line.d, ref);
            std::sort(ref.begin(), ref.end(), hit_before);
            const std::size_t b = bh.static_offsets[i], e = bh.static_offsets[i + 1];
            ASSERT_EQ(e - b, ref.size()) << "side " << side << " line " << i;
            for (std::size_t k = 0; k < ref.size(); ++k)
                ASSERT_EQ(bh.static_hits[b + k].patch_side, ref[k].patch_side) << "side " << side << " line " << i;
            std::size_t dyn = 0;
            for (int f = 0; f < frames; ++f) {
                for (const MfHit& h : reference_group_hits(ps, 0, line, f)) {
                    const std::size_t at = bh.dynamic_offsets[i] + dyn++;
                    ASSERT_LT(at, bh.dynamic_offsets[i + 1]) << "side " << side << " line " << i;
                    EXPECT_EQ(bh.dynamic_hits[at].frame, std::uint32_t(f));
                    EXPECT_EQ(bh.dynamic_hits[at].hit.patch_side, h.patch_side);
                }
            }
            ASSERT_EQ(bh.dynamic_offsets[i] + dyn, bh.dynamic_offsets[i + 1]) << "side " << side << " line " << i;
        }
    }
}

namespace {

// SimpleMorph (data/khronos/) with a double-sided material: its triangle's patches on both sides.
std::string double_sided_morph() {
    std::ifstream in(std::string(MFLM_DATA_DIR) + "/khronos/SimpleMorph.gltf");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t at = text.find("\"attributes\"");
    const std::size_t asset = text.find("\"asset\"");
    if (at == std::string::npos || asset == std::string::npos) return "";
    text.insert(asset, "\"materials\":[{\"doubleSided\":true}],\n  ");
    text.insert(at, "\"material\":0,\n          ");
    const std::string path = temp_path("double_sided_morph.gltf");
    // its buffer is embedded (a data: URI), so the copy stands alone
    std::ofstream(path) << text;
    return path;
}

}  // namespace

// A deforming mesh's group at each frame holds the file's triangles at that frame with grid
// records: a hit's place in one gives the patch that frame's patch triangles give (on both sides,
// for skins and morphs), and none is lost or counted twice.
TEST(PolygonHits, ADeformingMeshsTrianglesGiveItsPatchesAtEveryFrame) {
    const std::string morph = double_sided_morph();
    ASSERT_FALSE(morph.empty());
    for (const std::string& path : {std::string(MFLM_DATA_DIR) + "/khronos/SimpleSkin.gltf", morph,
                                    std::string(MFLM_DATA_DIR) + "/test1_room_skinned.gltf"}) {
        Scene scene = load_gltf_scene(path);
        const FrameRange fr = default_frames(scene, 24.0f);
        const PatchScene ps = prepare_patch_scene(scene, fr, 0.0f);
        const DeformedPatches& d = ps.deformed;
        ASSERT_GT(d.rows(), 0u) << path;
        MfLineParams prm = line_params(ps, 3);
        std::size_t hits = 0, differ = 0, outside = 0, groups = 0;
        for (const MotionGroup& g : ps.groups) {
            if (g.only_frame < 0 || g.only_frame % 7 != 0) continue;  // (every seventh frame)
            ++groups;
            const std::size_t f = std::size_t(g.only_frame);
            // that frame's patch triangles, and each patch's polygon at the frame
            std::vector<MfTriangle> tris;
            std::map<std::uint32_t, PatchPolygon> at_frame;
            for (std::size_t r = 0; r < d.rows(); ++r) {
                if (ps.groups[std::size_t(ps.group[d.patch[r]])].node != g.node) continue;  // (another node's)
                PatchPolygon q = ps.polygon[d.patch[r]];
                q.n_corners = 3;
                for (int j = 0; j < 3; ++j) q.corners[std::size_t(j)] = d.corners[(f * d.rows() + r) * 3 + std::size_t(j)];
                at_frame[d.patch[r]] = q;
                MfTriangle t{};
                for (int j = 0; j < 3; ++j) {
                    t.v0[j] = q.corners[0][j];
                    t.v1[j] = q.corners[1][j];
                    t.v2[j] = q.corners[2][j];
                }
                t.patch = d.patch[r];
                tris.push_back(t);
            }
            const Bvh patches = build_bvh(tris);
            EXPECT_LT(g.bvh.triangles.size() * 4, patches.triangles.size()) << path;
            std::vector<MfHit> got, want;
            for (std::uint32_t i = 0; i < 20000; ++i) {
                const MfLine line = mf_global_line(&prm, i);
                float o[3], dd[3];
                const MfAffine& inv = ps.tables_of(std::size_t(&g - ps.groups.data())).inverse[f];
                mf_apply_affine(&inv, line.o, 1.0f, o);
                mf_apply_affine(&inv, line.d, 0.0f, dd);
                got.clear();
                want.clear();
                reference_all_hits(g.bvh, o, dd, got);
                reference_all_hits(patches, o, dd, want);
                ASSERT_EQ(got.size(), want.size()) << path << " frame " << f << " line " << i;
                hits += got.size();
                differ += sorted_patches(got) != sorted_patches(want);
                for (const MfHit& h : got) {
                    const std::uint32_t p = h.patch_side & MF_PATCH_MASK;
                    ASSERT_TRUE(at_frame.count(p)) << path << ": a hit on patch " << p << ", not the mesh's";
                    const glm::vec3 x = glm::vec3(o[0], o[1], o[2]) + h.t * glm::vec3(dd[0], dd[1], dd[2]);
                    outside += !in_patch(at_frame[p], x, 1e-4f * ps.patch_size);
                }
            }
        }
        std::printf("%s: %zu groups, %zu hits, %zu lines differ\n", path.c_str(), groups, hits, differ);
        EXPECT_GT(groups, 0u);
        EXPECT_GT(hits, 100u) << path;
        EXPECT_EQ(outside, 0u) << path << ": hits placed on a patch they are not on";
        EXPECT_LE(differ, std::size_t(hits / 1000 + 1)) << path;
    }
}
