// test_contact.cpp — a lamp 0.1 mm under a ceiling: the ceiling is cut where the lamp covers it,
// the pieces of one patch covered alike pool their light (as little noisy as the patch they were
// cut from, the ceiling's light unchanged), and the renderer's vertex radiosity keeps the open
// ceiling apart from the dark gap.
#include <gtest/gtest.h>

#include <map>

#include "engine/contact_refine.h"
#include "render/vertex_radiosity.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

// A closed 1 m room (ρ 0.5) with a 0.3 m square lamp 0.1 mm under the middle of its ceiling,
// the lamp's edges off the ceiling's patch grid.
GScene lamp_room() {
    GScene g;
    g.materials = {{"wall", glm::vec3(0.5f)}, {"lamp", glm::vec3(0.0f), glm::vec3(1.0f)}};
    GMesh room;
    room.name = "room";
    room.box(glm::vec3(0.0f), glm::vec3(1.0f), true);
    GMesh lamp;
    lamp.name = "lamp";
    lamp.material = 1;
    const float y = 1.0f - 1e-4f, a = 0.33f, b = 0.63f;
    lamp.quad_facing({a, y, a}, {b, y, a}, {b, y, b}, {a, y, b}, {0.5f, 0.0f, 0.5f});
    g.meshes = {room, lamp};
    return g;
}

}  // namespace

TEST(Contact, CutPiecesPoolTheirLightAndKeepTheCeilingsTotal) {
    PatchScene ps = prepared(lamp_room(), "c_lamp.gltf", 0.1f);
    ASSERT_GT(ps.meshing.contact_splits, 0u);
    std::size_t covered = 0, mixed = 0, pooled = 0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        covered += ps.cover[p] == kCovered;
        mixed += ps.cover[p] == kMixed;
        pooled += ps.pool[p] != p;
        EXPECT_EQ(ps.cover[ps.pool[p]], ps.cover[p]);  // a pool is covered alike
    }
    EXPECT_GT(covered, 0u);
    EXPECT_GT(mixed, 0u);
    EXPECT_GT(pooled, 0u);

    SolveOptions o;
    o.lines = 200000;
    const Solution with = solve(test_cl(), ps, o);
    PatchScene alone = ps;
    alone.pool.clear();  // every piece its own estimate
    const Solution without = solve(test_cl(), alone, o);
    // pooling moves light between the pieces of a patch, never in or out of the ceiling
    EXPECT_NEAR(mesh_radiosity(ps, with, "room", 0), mesh_radiosity(alone, without, "room", 0),
                1e-6 * mesh_radiosity(alone, without, "room", 0));
    // one value per pool, and the open pieces as steady as whole patches: their spread around
    // their pool's mean shrinks to nothing, where each piece alone scatters
    std::map<std::uint32_t, std::vector<std::uint32_t>> pools;
    for (std::uint32_t p = 0; p < ps.patch_count(); ++p)
        if (ps.cover[p] == kOpen) pools[ps.pool[p]].push_back(p);
    double spread_with = 0.0, spread_without = 0.0;
    int n = 0;
    for (const auto& [root, members] : pools) {
        if (members.size() < 4) continue;
        for (std::uint32_t p : members) {
            EXPECT_FLOAT_EQ(with.radiosity_at(0, p, 0), with.radiosity_at(0, root, 0));
            spread_with += std::fabs(with.radiosity_at(0, p, 0) - with.radiosity_at(0, root, 0));
            spread_without += std::fabs(without.radiosity_at(0, p, 0) - without.radiosity_at(0, root, 0));
            ++n;
        }
    }
    ASSERT_GT(n, 0);
    EXPECT_LT(spread_with, 1e-3 * spread_without);
}

// Corners of open ceiling patches average open patches only: a covered neighbour (the dark gap
// under the lamp) would darken the ceiling beside the lamp.
TEST(Contact, OpenCornersDoNotAverageTheCoveredGap) {
    RadiosityAnimation r;
    r.first_frame = r.last_frame = 0;
    // three unit squares in a row sharing edges: open, covered, part-covered
    for (int k = 0; k < 3; ++k) {
        AnimationPatch p;
        p.area = 1.0f;
        p.normal = glm::vec3(0, 0, 1);
        p.reflectance = glm::vec3(0.5f);
        p.n_corners = 4;
        const float x = float(k);
        p.corners[0] = {x, 0, 0};
        p.corners[1] = {x + 1, 0, 0};
        p.corners[2] = {x + 1, 1, 0};
        p.corners[3] = {x, 1, 0};
        r.patches.push_back(p);
    }
    r.meshes.push_back({"ceiling", 0, 0, 3, -1});
    r.radiosity = {1, 1, 1, 0, 0, 0, 0.5f, 0.5f, 0.5f};
    index_patch_vertices(r);
    std::vector<glm::vec3> corners;
    VertexRadiosity(r).evaluate(r, 0, corners);
    EXPECT_FLOAT_EQ(corners[4 * 0 + 1].x, 0.5f);  // without cover: open and covered averaged
    r.cover = {kOpen, kCovered, kMixed};
    VertexRadiosity(r).evaluate(r, 0, corners);
    EXPECT_FLOAT_EQ(corners[4 * 0 + 1].x, 1.0f);  // the open patch's corner on the gap's edge
    EXPECT_FLOAT_EQ(corners[4 * 1 + 0].x, 0.0f);  // the covered one keeps to the covered
    EXPECT_FLOAT_EQ(corners[4 * 2 + 0].x, 0.5f);  // part-covered with no open neighbour: its own
}
