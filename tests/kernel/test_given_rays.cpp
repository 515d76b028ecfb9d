// test_given_rays.cpp — given rays (the first shot's, the chain end's) meet the moving objects
// only up to their first static place past the source, and their first places are the
// reference's at every frame.
#include <gtest/gtest.h>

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

// The patch first met past the source along a sorted list (kNoReceiver: none, or a back face).
std::uint32_t first_patch(const MfHit* b, const MfHit* e, std::uint32_t from, const PatchRoles& roles) {
    const MfHit* to = first_place(b, e, from, roles).to;
    return to ? to->patch_side & MF_PATCH_MASK : kNoReceiver;
}

}  // namespace

TEST(GivenRays, MeetMovingObjectsOnlyUpToTheirFirstStaticPlace) {
    const int frames = 25;
    PatchScene ps = prepared(wall_and_passing_cube(), "k_given_rays.gltf", 0.25f, 0, frames - 1);
    ASSERT_EQ(ps.groups.size(), 1u);
    const PatchRoles roles = patch_roles(ps);
    // rays from a light at x = -3 toward the wall, spread over the cube's face
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-0.2f, 0.2f);
    std::vector<MfLine> rays(4000);
    for (MfLine& r : rays) {
        const glm::vec3 o(-3.0f, u(rng), u(rng)), d = 6.0f * glm::normalize(glm::vec3(1.0f, 0.05f * u(rng), 0.05f * u(rng)));
        for (int a = 0; a < 3; ++a) {
            r.o[a] = o[a];
            r.d[a] = d[a];
        }
    }
    const std::vector<std::uint32_t> from(rays.size(), kNoReceiver);
    LineBatcher batcher(test_cl(), ps, 1, 0, frames);
    BatchHits bh;
    StageTimes times;
    batcher.run_given(rays, from, bh, times);

    std::size_t ref_dynamic = 0, cube_first = 0, wall_first = 0;
    std::vector<MfHit> frame_dyn, merged, stat, all;
    for (std::size_t r = 0; r < rays.size(); ++r) {
        std::vector<std::uint32_t> got(frames, kNoReceiver - 1);
        for_each_frame_list(bh, r, frames, frame_dyn, merged, [&](const MfHit* b, const MfHit* e, int fa, int fb) {
            for (int f = fa; f < fb; ++f) got[std::size_t(f)] = first_patch(b, e, kNoReceiver, roles);
        });
        stat.clear();
        reference_all_hits(ps.static_bvh, rays[r].o, rays[r].d, stat);
        for (int f = 0; f < frames; ++f) {
            const std::vector<MfHit> dyn = reference_group_hits(ps.groups[0], rays[r], f);
            ref_dynamic += dyn.size();
            all = stat;
            all.insert(all.end(), dyn.begin(), dyn.end());
            std::sort(all.begin(), all.end(), hit_before);
            const std::uint32_t want = first_patch(all.data(), all.data() + all.size(), kNoReceiver, roles);
            ASSERT_EQ(got[std::size_t(f)], want) << "ray " << r << " frame " << f;
            (ps.group[want] >= 0 ? cube_first : wall_first) += 1;
        }
    }
    std::printf("given rays: %zu dynamic hits kept of the reference's %zu; first places: cube %zu, wall %zu\n",
                bh.dynamic_hits.size(), ref_dynamic, cube_first, wall_first);
    EXPECT_GT(cube_first, rays.size() * 5) << "the cube must come first at some frames";
    EXPECT_GT(wall_first, rays.size() * 5) << "and the wall at others";
    // the cube behind the wall (about half the frames) is never met
    EXPECT_LT(double(bh.dynamic_hits.size()), 0.7 * double(ref_dynamic));
}
