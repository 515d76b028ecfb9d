// test_given_rays.cpp — given rays (the first shot's, the chain end's) meet the moving objects
// only up to their first static place past the source, and their first places are the
// reference's at every frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "engine/patch_rays.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

// A wall in the plane x = 0 facing -x, and a cube that flies through it from x = -1 (in front)
// to x = +1 (behind it) over one second.
GScene wall_and_passing_cube() {
    GScene s;
    s.materials.push_back(GMaterial{"grey", glm::vec3(0.5f)});
    GMesh wall;
    wall.name = "wall";
    wall.quad_facing({0, -2, -2}, {0, 2, -2}, {0, 2, 2}, {0, -2, 2}, {-1, 0, 0});
    s.meshes.push_back(wall);
    GMesh cube;
    cube.name = "cube";
    cube.box({-0.25f, -0.25f, -0.25f}, {0.25f, 0.25f, 0.25f});
    cube.key_times = {0.0f, 1.0f};
    cube.key_translations = {{-1, 0, 0}, {1, 0, 0}};
    s.meshes.push_back(cube);
    return s;
}

// A comb of 20 parallel squares across the wall, from x = -0.95 to 0.95, moving a little: a ray
// along x meets more of its squares at a frame than the dynamic kernel keeps (8), past the wall
// too.
GScene wall_and_comb() {
    GScene s = wall_and_passing_cube();
    GMesh& comb = s.meshes.back();
    comb.name = "comb";
    comb.positions.clear();
    comb.indices.clear();
    // its first tooth ten times over (coincident copies: one place of ten hits, more than the
    // kernel keeps even of the first place alone), then ten teeth
    for (int k = 0; k < 20; ++k) {
        const float x = -0.95f + 0.1f * float(std::max(0, k - 9));
        comb.quad_facing({x, -0.5f, -0.5f}, {x, 0.5f, -0.5f}, {x, 0.5f, 0.5f}, {x, -0.5f, 0.5f}, {-3, 0, 0});
    }
    comb.key_translations = {{0, 0, 0}, {0, 0.1f, 0}};
    return s;
}

// Rays from a light at x = -3 toward the wall, spread over the moving object.
std::vector<MfLine> rays_toward_the_wall(std::size_t n) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.2f, 0.2f);
    std::vector<MfLine> rays(n);
    for (MfLine& r : rays) {
        const glm::vec3 o(-3.0f, u(rng), u(rng)), d = 6.0f * glm::normalize(glm::vec3(1.0f, 0.05f * u(rng), 0.05f * u(rng)));
        for (int a = 0; a < 3; ++a) {
            r.o[a] = o[a];
            r.d[a] = d[a];
        }
    }
    return rays;
}

// The patch first met past the source along a sorted list (kNoReceiver: none, or a back face).
std::uint32_t first_patch(const MfHit* b, const MfHit* e, std::uint32_t from, const PatchRoles& roles) {
    const MfHit* to = first_place(b, e, from, roles).to;
    return to ? to->patch_side & MF_PATCH_MASK : kNoReceiver;
}

struct FirstPlaces {
    std::size_t kept_dynamic = 0, reference_dynamic = 0, moving_first = 0, static_first = 0, overflows = 0;
};

// The rays through run_given (from a light): at every frame, the same first place as the C++
// reference over the whole rays finds.
FirstPlaces expect_reference_first_places(const PatchScene& ps, const std::vector<MfLine>& rays, int frames) {
    const PatchRoles roles = patch_roles(ps);
    const std::vector<std::uint32_t> from(rays.size(), kNoReceiver);
    LineBatcher batcher(test_cl(), ps, 1, 0, frames);
    BatchHits bh;
    StageTimes times;
    batcher.run_given(rays, from, bh, times);
    FirstPlaces out;
    out.kept_dynamic = bh.dynamic_hits.size();
    out.overflows = bh.overflow_lines;
    std::vector<MfHit> frame_dyn, merged, stat, all;
    for (std::size_t r = 0; r < rays.size(); ++r) {
        std::vector<std::uint32_t> got(std::size_t(frames), kNoReceiver - 1);
        for_each_frame_list(bh, r, frames, frame_dyn, merged, [&](const MfHit* b, const MfHit* e, int fa, int fb) {
            for (int f = fa; f < fb; ++f) got[std::size_t(f)] = first_patch(b, e, kNoReceiver, roles);
        });
        stat.clear();
        reference_all_hits(ps.static_bvh, rays[r].o, rays[r].d, stat);
        for (int f = 0; f < frames; ++f) {
            const std::vector<MfHit> dyn = reference_group_hits(ps, 0, rays[r], f);
            out.reference_dynamic += dyn.size();
            all = stat;
            all.insert(all.end(), dyn.begin(), dyn.end());
            std::sort(all.begin(), all.end(), hit_before);
            const std::uint32_t want = first_patch(all.data(), all.data() + all.size(), kNoReceiver, roles);
            EXPECT_EQ(got[std::size_t(f)], want) << "ray " << r << " frame " << f;
            if (got[std::size_t(f)] != want) return out;
            (ps.group[want] >= 0 ? out.moving_first : out.static_first) += 1;
        }
    }
    return out;
}

}  // namespace

TEST(GivenRays, MeetMovingObjectsOnlyUpToTheirFirstStaticPlace) {
    const int frames = 25;
    PatchScene ps = prepared(wall_and_passing_cube(), "k_given_rays.gltf", 0.25f, 0, frames - 1);
    ASSERT_EQ(ps.groups.size(), 1u);
    const std::vector<MfLine> rays = rays_toward_the_wall(4000);
    const FirstPlaces fp = expect_reference_first_places(ps, rays, frames);
    std::printf("given rays: %zu dynamic hits kept of the reference's %zu; first places: cube %zu, wall %zu\n",
                fp.kept_dynamic, fp.reference_dynamic, fp.moving_first, fp.static_first);
    EXPECT_GT(fp.moving_first, rays.size() * 5) << "the cube must come first at some frames";
    EXPECT_GT(fp.static_first, rays.size() * 5) << "and the wall at others";
    // the cube behind the wall (about half the frames) is never met
    EXPECT_LT(double(fp.kept_dynamic), 0.7 * double(fp.reference_dynamic));
}

// More hits of a moving object at a frame than the kernel keeps are redone by the reference over
// the whole ray, which finds those past the first place too: still the same first places.
TEST(GivenRays, OverflowingAMovingObjectPastTheWallIsRedoneAlike) {
    const int frames = 10;
    PatchScene ps = prepared(wall_and_comb(), "k_given_comb.gltf", 0.5f, 0, frames - 1);
    ASSERT_EQ(ps.groups.size(), 1u);
    const FirstPlaces fp = expect_reference_first_places(ps, rays_toward_the_wall(500), frames);
    EXPECT_EQ(fp.static_first, 0u) << "the comb's first square comes before the wall";
    EXPECT_GT(fp.overflows, 1000u) << "the comb must overflow the kernel's 8 hits a frame";
}

// Rays along x whose y or z is that of the wall's edge lie in the plane of the wall's box faces
// (a zero direction component, the origin on the plane: 0 x inf): they still meet the wall, on
// its edge, as a loop over its triangles finds (the kernel once dropped such a box).
TEST(GivenRays, RaysInABoxsFacePlaneMeetWhatTheBoxHolds) {
    GScene s = wall_and_passing_cube();
    s.meshes.pop_back();  // the wall alone
    PatchScene ps = prepared(s, "k_given_edge.gltf", 0.5f, 0, 0);
    const PatchRoles roles = patch_roles(ps);
    std::vector<MfLine> rays;
    for (int k = 0; k < 40; ++k) {
        const float u = -1.9f + 3.8f * float(k) / 39.0f, edge = k % 2 == 0 ? -2.0f : 2.0f;
        MfLine r{};
        r.o[0] = -3.0f;
        r.d[0] = 6.0f;
        r.o[1] = k % 4 < 2 ? u : edge;  // along the y or the z edges
        r.o[2] = k % 4 < 2 ? edge : u;
        rays.push_back(r);
    }
    const std::vector<std::uint32_t> from(rays.size(), kNoReceiver);
    LineBatcher batcher(test_cl(), ps, 1, 0, 1);
    BatchHits bh;
    StageTimes times;
    batcher.run_given(rays, from, bh, times);
    std::size_t met = 0;
    for (std::size_t r = 0; r < rays.size(); ++r) {
        const MfLinePrep lp = mf_prepare_line(rays[r].o, rays[r].d);
        bool any = false;
        for (const MfTriangle& tr : ps.static_bvh.triangles) {
            float t, bary[2];
            int front;
            any = any || mf_intersect_triangle(&lp, tr.v0, tr.v1, tr.v2, &t, &front, bary);
        }
        const std::uint32_t got = first_patch(bh.static_hits.data() + bh.static_offsets[r],
                                              bh.static_hits.data() + bh.static_offsets[r + 1], kNoReceiver, roles);
        EXPECT_EQ(got != kNoReceiver, any) << "ray " << r;
        met += got != kNoReceiver;
    }
    EXPECT_GT(met, rays.size() / 4);  // (an edge is met from one side of its tie rule: half of them)
}
