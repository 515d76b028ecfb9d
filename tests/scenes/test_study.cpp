// test_study.cpp — the study on an analytic scene: the closed furnace is recognised, the error
// falls as lines^-1/2, multi-frame and independent errors agree, and the table and figures exist.
#include <gtest/gtest.h>

#include <filesystem>
#include <cmath>
#include <fstream>

#include "study/error_measures.h"
#include "pipeline/solve_job.h"
#include "study/study.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

TEST(ErrorMeasures, RmsWorstAndFlicker) {
    const std::vector<float> area = {1.0f, 3.0f};
    const float ref[6] = {1, 1, 1, 2, 2, 2};
    const float b[6] = {1.1f, 1.1f, 1.1f, 2, 2, 2};
    FrameError e = frame_error(b, ref, area);
    EXPECT_NEAR(e.rms, std::sqrt(1 * 3 * 0.01 / (1 * 3 + 3 * 12.0)), 1e-6);
    EXPECT_NEAR(e.worst, 0.1, 1e-6);
    // the same error in both frames: no flicker; a changed error where the reference holds: some
    EXPECT_NEAR(flicker(b, b, ref, ref, area), 0.0, 1e-12);
    EXPECT_GT(flicker(ref, b, ref, ref, area), 0.0);
    EXPECT_NEAR(log_log_slope({1, 10, 100}, {1, 0.1, 0.01}), -1.0, 1e-12);
}

TEST(Study, FurnaceConvergesAtMinusOneHalf) {
    StudyOptions o;
    o.scene_path = write_temp(furnace_room(1.0f, 0.6f, 1.0f), "s_furnace.gltf");
    o.output_dir = temp_path("s_furnace_study");
    std::filesystem::remove_all(o.output_dir);
    o.lines = {4000, 16000, 64000, 256000};
    o.frames_together = {1, 3};
    o.seeds = 4;
    o.patch_size = 1.0f / 6.0f;
    o.quiet = true;
    StudyResult r = run_study(o);
    EXPECT_NE(r.reference_kind.find("analytic"), std::string::npos) << r.reference_kind;
    EXPECT_EQ(r.rows.size(), 4u * 2u * 4u);
    std::printf("furnace study: slope %.3f\n", r.slope);
    EXPECT_NEAR(r.slope, -0.5, 0.1);
    EXPECT_GE(r.group_jump, 0.0);
    EXPECT_LE(r.group_jump, 1e-5);  // groups use the same lines: no jump
    // same lines and seed: the multi-frame error equals the independent error
    for (const auto& a : r.rows)
        for (const auto& b : r.rows)
            if (a.lines == b.lines && a.seed == b.seed && a.frames_together == 1 &&
                b.frames_together == 3) {
                EXPECT_NEAR(a.rms, b.rms, 1e-4 * a.rms);
            }
    for (const char* f : {"study.csv", "error_vs_lines.png", "time_per_frame.png", "error_vs_time.png"})
        EXPECT_TRUE(std::filesystem::exists(o.output_dir + "/" + f)) << f;
    std::ifstream csv(o.output_dir + "/study.csv");
    std::string header;
    std::getline(csv, header);
    EXPECT_NE(header.find("rms_error"), std::string::npos);
}

// Analytic scenes of data/ ship their answers (SCENE.answers.json): the study measures against
// them, and the error falls as lines^-1/2.
TEST(Study, AnswersFileIsTheReference) {
    StudyOptions o;
    o.scene_path = std::string(MFLM_DATA_DIR) + "/parallel_squares.gltf";
    o.output_dir = temp_path("s_answers_study");
    std::filesystem::remove_all(o.output_dir);
    o.lines = {10000, 40000, 160000, 640000};
    o.frames_together = {1};
    o.seeds = 16;
    o.patch_size = 0.25f;
    o.quiet = true;
    StudyResult r = run_study(o);
    EXPECT_NE(r.reference_kind.find("answers"), std::string::npos) << r.reference_kind;
    // one error per run (a mesh mean): the RMS over s seeds scatters by 1/sqrt(2s) in log units,
    // so the fitted slope's standard error is that over sqrt(sum (ln N - mean)^2)
    double mean_x = 0, sxx = 0;
    for (auto l : o.lines) mean_x += std::log(double(l)) / double(o.lines.size());
    for (auto l : o.lines) sxx += (std::log(double(l)) - mean_x) * (std::log(double(l)) - mean_x);
    const double sigma = 1.0 / std::sqrt(2.0 * o.seeds) / std::sqrt(sxx);
    std::printf("parallel squares study: slope %.3f (standard error %.3f)\n", r.slope, sigma);
    EXPECT_NEAR(r.slope, -0.5, 4 * sigma);
}

// A mesh whose answer is black (sliding_plate's receiver at frame 0, shadowed by the plate) has
// no relative error: it is measured against the frame's brightest answer, so every run gets a
// finite error, and a small one at enough lines.
TEST(Study, BlackAnswersAreMeasuredAgainstTheBrightest) {
    StudyOptions o;
    o.scene_path = std::string(MFLM_DATA_DIR) + "/sliding_plate.gltf";
    o.output_dir = temp_path("s_black_study");
    std::filesystem::remove_all(o.output_dir);
    o.lines = {50000};
    o.frames_together = {1, 2};
    o.seeds = 1;
    o.quiet = true;
    StudyResult r = run_study(o);
    EXPECT_NE(r.reference_kind.find("answers"), std::string::npos) << r.reference_kind;
    ASSERT_EQ(r.rows.size(), 2u);
    for (const auto& row : r.rows) {
        EXPECT_TRUE(std::isfinite(row.rms)) << row.frames_together << " frames";
        EXPECT_GE(row.rms, 0.0);
        EXPECT_LT(row.rms, 0.05);
        EXPECT_TRUE(std::isfinite(row.worst));
    }
}

// A still scene studied with its defaults against a one-frame reference: the default frames
// together are capped at its one frame, and no group jump applies.
TEST(Study, StillSceneWithDefaultsAndAOneFrameReference) {
    const std::string scene = write_temp(perpendicular_squares(0.5f, 1.0f), "s_still.gltf");
    SolveJob job;
    job.scene_path = scene;
    job.output_path = temp_path("s_still_ref.radani");
    job.patch_size = 0.25f;
    job.quiet = true;
    job.solve.lines = 200000;
    run_solve_job(job);
    StudyOptions o;
    o.scene_path = scene;
    o.output_dir = temp_path("s_still_study");
    std::filesystem::remove_all(o.output_dir);
    o.lines = {10000, 40000};
    o.reference = job.output_path;
    o.patch_size = 0.25f;
    o.quiet = true;
    StudyResult r = run_study(o);
    ASSERT_EQ(r.rows.size(), 2u);
    for (const auto& row : r.rows) EXPECT_EQ(row.frames_together, 1);
    EXPECT_LT(r.group_jump, 0.0);
    std::ifstream summary(o.output_dir + "/summary.txt");
    std::string text((std::istreambuf_iterator<char>(summary)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("group_jump n/a"), std::string::npos) << text;
}
