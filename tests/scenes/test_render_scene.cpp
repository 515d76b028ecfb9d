// test_render_scene.cpp — solve and render end to end: a closed room whose every surface emits and
// reflects holds radiance B/pi = E/(pi (1 - rho)) in every EXR pixel, with no holes at shared
// edges; the camera animation of the default scene drives the frames.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/image_io.h"
#include "pipeline/render_job.h"
#include "pipeline/solve_job.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {
// Solves and renders a closed room whose every surface emits le and reflects rho; checks that
// every EXR pixel holds B / pi = le / (1 - rho).
void check_closed_room(bool with_camera) {
    const float rho = 0.5f, le = 0.5f;
    GScene g = furnace_room(2.0f, rho, le);
    if (with_camera) {
        GCamera cam;  // inside, looking at a wall and its edges
        cam.name = "inside";
        cam.yfov = 1.2f;
        cam.translation = glm::vec3(0.7f, 0.8f, 0.9f);
        cam.rotation = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
        g.cameras.push_back(cam);
    }
    SolveJob job;
    job.scene_path = write_temp(g, with_camera ? "r_room_cam.gltf" : "r_room_auto.gltf");
    job.patch_size = 0.25f;
    job.quiet = true;
    job.solve.lines = 300000;
    SolveJobResult res = run_solve_job(job);
    const std::string dir = temp_path(with_camera ? "r_room_cam" : "r_room_auto");
    std::filesystem::remove_all(dir);
    RenderJob rj;
    rj.output_dir = dir;
    rj.format = "exr";
    rj.width = 80;
    rj.height = 60;
    rj.quiet = true;
    RenderResult rr = run_render_job(res.radani, rj);
    EXPECT_EQ(rr.camera, with_camera ? "inside" : "auto");
    int w, h;
    std::vector<float> img = read_image(dir + "/frame_0000.exr", &w, &h);
    ASSERT_EQ(w, 80);
    ASSERT_EQ(h, 60);
    const double expected = le / (1.0 - rho);  // B / pi with B = pi le / (1 - rho)
    double sum = 0, lowest = 1e30;
    for (std::size_t i = 0; i < img.size(); i += 3) {
        sum += img[i];
        lowest = std::min(lowest, double(img[i]));
    }
    const double mean = sum / double(img.size() / 3);
    std::printf("closed room EXR: mean %.4f, lowest %.4f, expected %.4f\n", mean, lowest, expected);
    EXPECT_NEAR(mean / expected, 1.0, 0.03);
    EXPECT_GT(lowest, 0.6 * expected);
}
}  // namespace

TEST(RenderScene, ClosedRoomExrHoldsBOverPiEverywhere) { check_closed_room(true); }

// Without a camera the automatic view of an enclosed scene is from inside: still B / pi everywhere.
TEST(RenderScene, ClosedRoomWithoutACameraIsSeenFromInside) { check_closed_room(false); }

TEST(RenderScene, DefaultSceneFramesDifferAndFollowTheCamera) {
    SolveJob job;
    job.scene_path = std::string(MFLM_DATA_DIR) + "/cornell_box.gltf";
    job.quiet = true;
    job.last_frame = 47;
    job.solve.lines = 50000;
    SolveJobResult res = run_solve_job(job);
    ASSERT_EQ(res.radani.cameras.size(), 1u);
    const auto& cw = res.radani.cameras[0].world;
    ASSERT_EQ(cw.size(), 48u * 12u);
    EXPECT_NEAR(cw[3], 0.278f, 1e-5f);             // frame 0 translation x
    EXPECT_NEAR(cw[47 * 12 + 3], 0.2f, 1e-5f);     // last frame
    EXPECT_NEAR(cw[47 * 12 + 11], -0.62f, 1e-5f);
    const std::string dir = temp_path("r_cornell");
    std::filesystem::remove_all(dir);
    RenderJob rj;
    rj.output_dir = dir;
    rj.width = 64;
    rj.height = 64;
    rj.first_frame = 0;
    rj.last_frame = 47;
    rj.quiet = true;
    run_render_job(res.radani, rj);
    int w, h;
    auto a = read_image(dir + "/frame_0000.png", &w, &h);
    auto b = read_image(dir + "/frame_0047.png", &w, &h);
    double diff = 0;
    for (std::size_t i = 0; i < a.size(); ++i) diff += std::fabs(a[i] - b[i]);
    EXPECT_GT(diff / double(a.size()), 0.01);  // the camera and the block moved
    EXPECT_TRUE(std::filesystem::exists(dir + "/frame_0023.png"));
}

TEST(SolveJob, ProfileHoldsEveryStageAndCount) {
    SolveJob job;
    job.scene_path = write_temp(sliding_plate(4), "p_profile.gltf");
    job.output_path = temp_path("p_profile.radani");
    job.profile_path = temp_path("p_profile.json");
    job.patch_size = 0.5f;
    job.quiet = true;
    job.solve.lines = 20000;
    std::filesystem::remove(job.profile_path);
    run_solve_job(job);
    std::ifstream in(job.profile_path);
    auto doc = nlohmann::json::parse(in);
    for (const char* k : {"line_generation", "intersect", "merge", "transfer", "first_shot", "io"})
        EXPECT_GE(doc["stages"][k].get<double>(), 0.0) << k;
    EXPECT_EQ(doc["counts"]["lines"].get<std::uint64_t>(), 20000u);
    EXPECT_GT(doc["counts"]["hits"].get<std::uint64_t>(), doc["counts"]["dynamic_hits"].get<std::uint64_t>());
    EXPECT_GT(doc["counts"]["dynamic_hits"].get<std::uint64_t>(), 0u);
}
