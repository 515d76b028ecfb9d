// test_frame_states.cpp — frames that are the same frame are solved once: a still scene under a
// moving camera is one state, an object at rest shares its frames, and every frame still has the
// very numbers it gets when every frame is solved as its own.
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/frame_states.h"
#include "io/radani.h"
#include "pipeline/solve_job.h"
#include "support/test_scenes.h"
#include "support/test_util.h"

namespace mflm::testing {
namespace {

// Two squares facing each other, lit, and a camera flying past them over two seconds.
GScene still_scene_moving_camera() {
    GScene s = parallel_squares(1.0f, 0.5f, 1.0f);
    GCamera cam;
    cam.name = "walker";
    cam.translation = glm::vec3(0.5f, -3.0f, 0.5f);
    cam.rotation = glm::vec4(0.7071068f, 0.0f, 0.0f, 0.7071068f);  // looking down +y
    cam.key_times = {0.0f, 2.0f};
    cam.key_translations = {glm::vec3(-0.5f, -3.0f, 0.5f), glm::vec3(1.5f, -3.0f, 0.5f)};
    s.cameras.push_back(cam);
    return s;
}

// The sliding plate moving over frames 0-19, then resting where it stopped until frame 59.
GScene plate_at_rest() {
    GScene s = sliding_plate(20);
    GMesh& plate = s.meshes.back();
    plate.key_times = {0.0f, 19.0f / 24.0f, 59.0f / 24.0f};
    plate.key_translations = {glm::vec3(0.0f), glm::vec3(1.0f, 0.0f, 0.0f), glm::vec3(1.0f, 0.0f, 0.0f)};
    return s;
}

SolveJob job_for(const std::string& scene, const std::string& out, std::uint64_t lines) {
    SolveJob job;
    job.scene_path = scene;
    job.output_path = out;
    job.quiet = true;
    job.patch_size = 0.05f;  // 800 patches: the camera's 49 poses are not most of the file
    job.solve.lines = lines;
    return job;
}

TEST(FrameStates, AStillSceneUnderAMovingCameraIsOneSolution) {
    const std::string scene = write_temp(still_scene_moving_camera(), "fs_still.gltf");
    const std::string all = temp_path("fs_still_all.radani"), one = temp_path("fs_still_one.radani");
    run_solve_job(job_for(scene, all, 200000));
    SolveJob single = job_for(scene, one, 200000);
    single.first_frame = 0;
    single.last_frame = 0;
    run_solve_job(single);
    const RadiosityAnimation r = read_radani(all), r1 = read_radani(one);
    ASSERT_EQ(r.frame_count(), 49);
    EXPECT_EQ(r.solution_count(), 1);
    EXPECT_EQ(r.radiosity.size(), r1.radiosity.size());
    // every frame's light is frame 0's, to the bit; the camera still moves frame by frame
    for (int f = 0; f < r.frame_count(); ++f)
        for (std::size_t i = 0; i < r.patches.size() * 3; ++i)
            ASSERT_EQ(r.frame_radiosity(f)[i], r1.radiosity[i]) << "frame " << f;
    ASSERT_EQ(r.cameras.size(), 1u);
    EXPECT_NE(r.cameras[0].world[3], r.cameras[0].world[48 * 12 + 3]);
    // the file: one solution and 49 camera poses, not 49 solutions
    EXPECT_LT(double(std::filesystem::file_size(all)), 1.5 * double(std::filesystem::file_size(one)));
}

TEST(FrameStates, AnObjectAtRestSharesItsFrames) {
    const PatchScene full = prepared(plate_at_rest(), "fs_rest.gltf", 0.25f);
    ASSERT_EQ(full.frames.count(), 60);
    PatchScene kept = full;
    keep_distinct_states(kept);
    EXPECT_EQ(kept.state_count(), 20);  // frames 0-19; 20-59 are frame 19
    for (int f = 19; f < 60; ++f) EXPECT_EQ(kept.states.of_frame[std::size_t(f)], 19u) << f;
    // each frame's numbers are those of the solve that keeps every frame its own
    const Solution a = run_solve(full, 150000), b = run_solve(kept, 150000);
    ASSERT_EQ(b.radiosity.size(), a.radiosity.size() / 3);
    for (int f = 0; f < 60; ++f)
        for (std::size_t p = 0; p < full.patch_count(); ++p)
            for (int c = 0; c < 3; ++c)
                ASSERT_EQ(b.radiosity_at(f, p, c), a.radiosity_at(f, p, c)) << "frame " << f << " patch " << p;
    EXPECT_LT(b.counter_bytes, a.counter_bytes * 45 / 100);
}

// With bundles, a resting group's frames are rasterized once and their hits copied: every frame
// still equals its independent solve to the bit.
TEST(FrameStates, AnObjectAtRestWithBundlesGivesEveryFrameItsOwnSolve) {
    const PatchScene ps = prepared(plate_at_rest(), "fs_rest_bundles.gltf", 0.25f);
    SolveOptions o;
    o.lines = 60000;
    o.lines_from = LineSource::Bundles;
    const Solution together = solve(test_cl(), ps, o);
    o.group = 7;  // (runs at rest cut by the passes)
    const Solution grouped = solve(test_cl(), ps, o);
    o.group = 0;
    o.independent = true;
    const Solution alone = solve(test_cl(), ps, o);
    ASSERT_EQ(together.radiosity.size(), alone.radiosity.size());
    for (std::size_t i = 0; i < together.radiosity.size(); ++i) {
        ASSERT_EQ(together.radiosity[i], alone.radiosity[i]) << "value " << i;
        ASSERT_EQ(grouped.radiosity[i], alone.radiosity[i]) << "value " << i << ", groups of 7";
    }
    EXPECT_GT(together.counts.dynamic_hits, 0u);
    EXPECT_EQ(together.counts.dynamic_hits, alone.counts.dynamic_hits);  // every copied hit counted
}

TEST(FrameStates, AMovingLightOrMaterialKeepsItsFramesApart) {
    GScene s = parallel_squares(1.0f, 0.5f, 1.0f);
    GLight lamp;
    lamp.name = "lamp";
    lamp.translation = glm::vec3(0.5f, 0.5f, 0.5f);
    lamp.intensity = 2.0f;
    lamp.intensity_times = {0.0f, 0.5f, 1.0f};
    lamp.intensity_keys = {2.0f, 4.0f, 4.0f};  // brightens over 12 frames, then holds
    s.lights.push_back(lamp);
    PatchScene ps = prepared(s, "fs_light.gltf", 0.25f);
    ASSERT_EQ(ps.frames.count(), 25);
    keep_distinct_states(ps);
    EXPECT_EQ(ps.state_count(), 13);
    ASSERT_EQ(ps.lights.size(), 1u);
    EXPECT_EQ(ps.lights[0].intensity.size(), 13u);
}

}  // namespace
}  // namespace mflm::testing
