// test_deforming.cpp — meshes that change shape (morph weights animated, skins): a closed furnace
// stays exact while a plate inside it stretches (per-frame areas in the transfer), every frame
// equals its independent solve, and the Khronos SimpleSkin under a lamp moves its light and its
// image frame to frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/frame_states.h"
#include "io/image_io.h"
#include "io/radani.h"
#include "pipeline/render_job.h"
#include "pipeline/solve_job.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A closed furnace (side 2, every face emitting le and reflecting rho) holding a double-sided
// plate of the same material whose morph target stretches it to twice its area and tilts it
// over frames 0-4: B = pi le / (1 - rho) on every patch at every frame, whatever the plate's shape.
GScene stretching_plate_furnace(float rho, float le) {
    GScene s = furnace_room(2.0f, rho, le);
    s.materials[0].double_sided = false;
    s.materials.push_back({"plate", glm::vec3(rho), glm::vec3(le), 1.0f, true});
    GMesh plate;
    plate.name = "plate";
    plate.material = 1;
    plate.quad({0.5f, 0.5f, 1.0f}, {1.5f, 0.5f, 1.0f}, {1.5f, 1.0f, 1.0f}, {0.5f, 1.0f, 1.0f});
    plate.morph_targets.push_back(std::vector<glm::vec3>(plate.positions.size(), glm::vec3(0.0f)));
    for (std::size_t v = 0; v < plate.positions.size(); ++v)
        if (plate.positions[v].y > 0.75f) plate.morph_targets[0][v] = glm::vec3(0.0f, 0.5f, 0.3f);
    plate.weight_times = {0.0f, 4.0f / 24.0f};
    plate.weight_keys = {0.0f, 1.0f};
    s.meshes.push_back(plate);
    return s;
}

}  // namespace

TEST(Deforming, AFurnaceStaysExactWhileAPlateInsideStretches) {
    const float rho = 0.5f, le = 0.2f;
    const PatchScene ps = prepared(stretching_plate_furnace(rho, le), "d_plate.gltf", 0.25f);
    ASSERT_EQ(ps.frames.count(), 5);
    ASSERT_GT(ps.deformed.rows(), 0u);
    EXPECT_EQ(ps.groups.size(), 5u);  // the plate at each frame
    double first = 0.0, last = 0.0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p)
        if (ps.deformed.row_of(p) >= 0) {
            first += ps.area_at(p, 0);
            last += ps.area_at(p, 4);
        }
    EXPECT_NEAR(first, 2 * 0.5, 1e-4);  // both sides
    EXPECT_NEAR(last, 2 * 1.0 * std::sqrt(1.0 * 1.0 + 0.3 * 0.3), 1e-3);
    const Solution together = run_solve(ps, 300000);
    const double exact = kPi * le / (1.0 - rho);
    for (int f = 0; f < 5; ++f)
        for (const char* mesh : {"room", "plate"}) {
            const double got = mesh_radiosity(ps, together, mesh, f);
            std::printf("stretching plate, frame %d, %s: B %.5f, exact %.5f\n", f, mesh, got, exact);
            EXPECT_NEAR(got / exact, 1.0, 0.01) << mesh << " at frame " << f;
        }
    expect_same_radiosity(together, run_solve(ps, 300000, true), "multi-frame against independent");
    expect_same_radiosity(run_solve(ps, 100000, false, 0.0), run_solve(ps, 100000, true, 0.0), "without the first shot");
    // groups of frames solved in turn (passes starting past frame 0) equal the one pass, and
    // Jacobi's frames their independent solves
    SolveOptions g;
    g.lines = 100000;
    const Solution one_pass = solve(test_cl(), ps, g);
    g.group = 2;
    expect_same_radiosity(solve(test_cl(), ps, g), one_pass, "groups of 2 frames");
    expect_same_radiosity(run_solve(ps, 100000, false, 1.0, TransferRule::Jacobi),
                          run_solve(ps, 100000, true, 1.0, TransferRule::Jacobi), "jacobi", 1e-4);
    // bundles of parallel lines meet each frame's group at its own frame too
    SolveOptions o;
    o.lines = 300000;
    o.lines_from = LineSource::Bundles;
    const Solution bundles = solve(test_cl(), ps, o);
    o.independent = true;
    expect_same_radiosity(bundles, solve(test_cl(), ps, o), "bundles");
    for (int f = 0; f < 5; ++f)
        EXPECT_NEAR(mesh_radiosity(ps, bundles, "plate", f) / exact, 1.0, 0.01) << "bundles, frame " << f;
}

// The Khronos SimpleSkin strip (data/khronos/SimpleSkin.gltf) bending about its joint, lit by a
// point lamp in front of it and seen by a camera: its patches follow the skin, its light changes
// frame to frame, every frame equals its independent solve, and the rendered frames differ.
TEST(Deforming, TheKhronosSimpleSkinMovesItsLightAndItsImage) {
    std::ifstream in(std::string(MFLM_DATA_DIR) + "/khronos/SimpleSkin.gltf");
    nlohmann::json j = nlohmann::json::parse(in);
    j["materials"] = {{{"name", "grey"}, {"doubleSided", true},
                       {"pbrMetallicRoughness", {{"baseColorFactor", {0.6, 0.6, 0.6, 1.0}}, {"metallicFactor", 0.0}}}}};
    j["meshes"][0]["primitives"][0]["material"] = 0;
    j["extensionsUsed"] = {"KHR_lights_punctual"};
    j["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "point"}, {"intensity", 2.0 * kLumensPerWatt}}};
    j["nodes"].push_back({{"name", "lamp"}, {"translation", {0.3, 1.2, 1.0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    j["cameras"] = {{{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 0.01}}}}};
    j["nodes"].push_back({{"name", "eye"}, {"camera", 0}, {"translation", {0.0, 1.0, 4.0}}});
    j["scenes"][0]["nodes"].push_back(j["nodes"].size() - 2);
    j["scenes"][0]["nodes"].push_back(j["nodes"].size() - 1);
    const std::string path = temp_path("d_simple_skin.gltf");
    std::ofstream(path) << j.dump();

    const Scene scene = load_gltf_scene(path);
    FrameRange frames = default_frames(scene, 2.0f);  // 0 .. 5.5 s at 2 fps: 12 frames
    ASSERT_EQ(frames.count(), 12);
    const PatchScene ps = prepare_patch_scene(scene, frames, 0.1f);
    ASSERT_GT(ps.deformed.rows(), 0u);
    const Solution together = run_solve(ps, 200000);
    expect_same_radiosity(together, run_solve(ps, 200000, true), "SimpleSkin");
    // the strip's upper end turns away from the lamp and back: its light changes
    const double upper0 = mesh_radiosity(ps, together, "node0", 0), upper2 = mesh_radiosity(ps, together, "node0", 2);
    std::printf("SimpleSkin: mean B at frame 0 %.5f, at frame 2 (1 s, turned 90 degrees) %.5f\n", upper0, upper2);
    EXPECT_GT(std::fabs(upper0 - upper2), 0.01 * upper0);

    SolveJob job;
    job.scene_path = path;
    job.fps = 2.0f;
    job.patch_size = 0.1f;
    job.quiet = true;
    job.solve.lines = 100000;
    const std::string radani = temp_path("d_simple_skin.radani");
    job.output_path = radani;
    run_solve_job(job);
    RadiosityAnimation r = read_radani(radani);
    ASSERT_FALSE(r.deformed_row.empty());
    PatchScene job_ps = prepare_patch_scene(scene, frames, 0.1f);
    keep_distinct_states(job_ps);  // (the skin comes back to a pose: its frames share solutions)
    EXPECT_EQ(r.solution_count(), job_ps.state_count());
    EXPECT_EQ(r.deformed_corners, job_ps.deformed.corners);  // the DFRM round trip
    // the same light everywhere at every frame: the images can differ by the geometry alone
    std::fill(r.radiosity.begin(), r.radiosity.end(), 1.0f);
    const std::string dir = temp_path("d_simple_skin_frames");
    std::filesystem::remove_all(dir);
    RenderJob rj;
    rj.output_dir = dir;
    rj.format = "exr";
    rj.width = 64;
    rj.height = 64;
    rj.exposure = 1.0f;
    rj.quiet = true;
    run_render_job(r, rj);
    int w = 0, h = 0;
    const std::vector<float> a = read_image(dir + "/frame_0000.exr", &w, &h), b = read_image(dir + "/frame_0002.exr", &w, &h);
    ASSERT_EQ(a.size(), b.size());
    double lit_a = 0, lit_b = 0, differ = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        lit_a += a[i] > 0.0f;
        lit_b += b[i] > 0.0f;
        differ += std::fabs(a[i] - b[i]) > 1e-4f;
    }
    EXPECT_GT(lit_a, 0.02 * double(a.size()));
    EXPECT_GT(lit_b, 0.02 * double(b.size()));
    EXPECT_GT(differ, 0.01 * double(a.size()));  // the strip's upper half stands elsewhere
}

// A plate that grows from nothing (its morph target opens two coincident vertex pairs into a unit
// square over frames 0-4) under the sun: no NaN where it has no area, and at every frame the
// power it reflects is rho E A(f).
TEST(Deforming, APlateGrowingFromNothingReflectsRhoEA) {
    GScene s;
    s.materials.push_back({"grey", glm::vec3(0.5f), glm::vec3(0.0f), 1.0f, false});
    GMesh plate;
    plate.name = "plate";
    plate.quad({0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {0, 0, 0});  // collapsed: no area at weight 0
    plate.morph_targets.push_back({glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(0, 1, 0), glm::vec3(0, 1, 0)});
    plate.weight_times = {0.0f, 4.0f / 24.0f};
    plate.weight_keys = {0.0f, 1.0f};
    s.meshes.push_back(plate);
    GLight sun;
    sun.name = "sun";
    sun.type = "directional";
    sun.intensity = 2.0f * kLumensPerWatt;
    sun.translation = {0.5f, 0.5f, 3.0f};
    s.lights.push_back(sun);
    const PatchScene ps = prepared(s, "d_growing.gltf", 0.2f);
    ASSERT_EQ(ps.frames.count(), 5);
    ASSERT_GT(ps.deformed.rows(), 0u);
    const Solution sol = run_solve(ps, 300000);
    for (float b : sol.radiosity) ASSERT_TRUE(std::isfinite(b));
    for (int f = 0; f < 5; ++f) {
        double a = 0.0, power = 0.0;
        for (std::size_t p = 0; p < ps.patch_count(); ++p) {
            a += ps.area_at(p, f);
            power += double(ps.area_at(p, f)) * double(sol.radiosity_at(f, p, 0));
        }
        EXPECT_NEAR(a, f / 4.0, 1e-4) << "frame " << f;
        if (f > 0) {
            EXPECT_NEAR(power / (0.5 * 2.0 * a), 1.0, 0.03) << "frame " << f;
        }
    }
}

// The Khronos SimpleMorph triangle (its apex driven by two morph targets' animated weights) under
// the sun: its area follows the weights (0.25, 0.75, 1.25, 0.75, 0.25 at t = 0..4), the power it
// reflects is rho E A at every frame (a directional light of E = 2 W/m^2 straight down), and every
// frame equals its independent solve.
TEST(Deforming, TheKhronosSimpleMorphTakesLightInProportionToItsArea) {
    std::ifstream in(std::string(MFLM_DATA_DIR) + "/khronos/SimpleMorph.gltf");
    nlohmann::json j = nlohmann::json::parse(in);
    j["materials"] = {{{"name", "grey"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1.0}}, {"metallicFactor", 0.0}}}}};
    j["meshes"][0]["primitives"][0]["material"] = 0;
    j["extensionsUsed"] = {"KHR_lights_punctual"};
    j["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "directional"}, {"intensity", 2.0 * kLumensPerWatt}}};
    j["nodes"].push_back({{"name", "sun"}, {"translation", {0.5, 1.0, 5.0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    j["scenes"][0]["nodes"].push_back(j["nodes"].size() - 1);
    const std::string path = temp_path("d_simple_morph.gltf");
    std::ofstream(path) << j.dump();
    const Scene scene = load_gltf_scene(path);
    const FrameRange frames = default_frames(scene, 1.0f);  // t = 0 .. 4
    ASSERT_EQ(frames.count(), 5);
    const PatchScene ps = prepare_patch_scene(scene, frames, 0.1f);
    ASSERT_EQ(ps.deformed.rows(), ps.patch_count());
    const Solution together = run_solve(ps, 300000);
    expect_same_radiosity(together, run_solve(ps, 300000, true), "SimpleMorph");
    const double area[] = {0.25, 0.75, 1.25, 0.75, 0.25};
    for (int f = 0; f < 5; ++f) {
        double a = 0.0, power = 0.0;
        for (std::size_t p = 0; p < ps.patch_count(); ++p) {
            a += ps.area_at(p, f);
            power += double(ps.area_at(p, f)) * double(together.radiosity_at(f, p, 0));
        }
        EXPECT_NEAR(a, area[f], 1e-4) << "frame " << f;
        const double exact = 0.5 * 2.0 * area[f];
        std::printf("SimpleMorph frame %d: area %.4f, power %.6f W, about %.6f W\n", f, a, power, exact);
        EXPECT_NEAR(power / exact, 1.0, 0.02) << "frame " << f;
    }
}

// The default patch size of a mesh whose shape changes comes from its greatest shapes, as its
// cut does: SimpleMorph's triangle grows from 0.25 at its first frame to 1.25 (t = 2 s), so the
// size is sqrt(1.25 / 4000) rounded to two digits. Sized by the first frame, it was 0.0079,
// which cut the grown triangle into 104,329 patches (3 GB for a one-triangle file at 24 fps).
TEST(Deforming, TheDefaultPatchSizeIsAMorphsGreatestShapes) {
    const Scene scene = load_gltf_scene(std::string(MFLM_DATA_DIR) + "/khronos/SimpleMorph.gltf");
    const FrameRange frames = default_frames(scene, 24.0f);
    ASSERT_EQ(frames.count(), 97);
    const PatchScene ps = prepare_patch_scene(scene, frames, 0.0f);
    EXPECT_NEAR(ps.patch_size, 0.018f, 1e-6f);
    EXPECT_LT(ps.patch_count(), 30000u);
    // whatever frames are meshed (before the triangle is at its greatest, past the animation's
    // end), the same size: parts of a solve must be cut alike
    FrameRange early = frames, longer = frames;
    early.last = 12;
    longer.last = 130;
    EXPECT_EQ(prepare_patch_scene(scene, early, 0.0f).patch_size, ps.patch_size);
    EXPECT_EQ(prepare_patch_scene(scene, longer, 0.0f).patch_size, ps.patch_size);
    // with no times a scene is measured as it stands: the first frame's pose (area 0.25) alone
    EXPECT_NEAR(default_patch_size(scene.posed_at(frames.time(frames.first))), 0.0079f, 1e-6f);
}

namespace {

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Two patch scenes' patches, deformed rows, line space and motion groups, to the bit.
void expect_same_tables(const PatchScene& made, const PatchScene& cut) {
    EXPECT_TRUE(same_bytes(made.area, cut.area)) << "the greatest areas: every frame's";
    EXPECT_TRUE(same_bytes(made.normal, cut.normal));
    ASSERT_EQ(made.polygon.size(), cut.polygon.size());
    for (std::size_t p = 0; p < made.polygon.size(); ++p)  // (a triangle's fourth corner is unset)
        for (int c = 0; c < 3; ++c) {
            ASSERT_EQ(made.polygon[p].corners[std::size_t(c)], cut.polygon[p].corners[std::size_t(c)]) << "patch " << p;
            ASSERT_EQ(made.polygon[p].uv[std::size_t(c)], cut.polygon[p].uv[std::size_t(c)]);
        }
    EXPECT_TRUE(same_bytes(made.group, cut.group));
    EXPECT_TRUE(same_bytes(made.deformed.corners, cut.deformed.corners));
    EXPECT_TRUE(same_bytes(made.deformed.area, cut.deformed.area));
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(made.box_min[a], cut.box_min[a]) << "the line space: every frame's";
        EXPECT_EQ(made.box_max[a], cut.box_max[a]);
    }
    EXPECT_EQ(made.radius, cut.radius);
    ASSERT_EQ(made.groups.size(), cut.groups.size());
    for (std::size_t g = 0; g < made.groups.size(); ++g) {
        const MotionGroup &m = made.groups[g], &c = cut.groups[g];
        EXPECT_EQ(m.only_frame, c.only_frame);
        EXPECT_EQ(m.tables, c.tables);
        EXPECT_TRUE(same_bytes(m.bvh.triangles, c.bvh.triangles)) << "group " << g;
        EXPECT_TRUE(same_bytes(m.bvh.cells, c.bvh.cells));
        EXPECT_TRUE(same_bytes(m.forward, c.forward));
        EXPECT_TRUE(same_bytes(m.inverse, c.inverse));
        EXPECT_TRUE(same_bytes(m.frame_boxes, c.frame_boxes));
        for (int a = 0; a < 3; ++a) {
            EXPECT_EQ(m.volume_min[a], c.volume_min[a]);
            EXPECT_EQ(m.volume_max[a], c.volume_max[a]);
        }
    }
}

}  // namespace

TEST(Deforming, APartMakesItsOwnFramesShapesAsTheWholeMakesThem) {
    // the Khronos SimpleSkin over its whole animation: meshed whole and cut to a part's frames
    // (what a part solved), and meshed with the part's frames alone made: the same tables to the
    // bit, for a part at the start (the first group, holding the tables, kept) and one inside
    // (it dropped: the part's first holds them), and again once frames that are the same state
    // are joined
    const Scene scene = load_gltf_scene(std::string(MFLM_DATA_DIR) + "/khronos/SimpleSkin.gltf");
    const FrameRange whole = default_frames(scene, 24.0f);
    ASSERT_GT(whole.count(), 100);
    for (const auto& [first, last] : {std::pair{0, 3}, std::pair{40, 45}}) {
        SCOPED_TRACE("frames " + std::to_string(first) + "-" + std::to_string(last));
        FrameRange part = whole;
        part.first = first;
        part.last = last;
        PatchScene cut = prepare_patch_scene(scene, whole, 0.1f);
        ASSERT_EQ(cut.groups.size(), std::size_t(whole.count()));  // the skin at each frame
        // one set of per-frame tables for them all (not a set each: the square of the frames)
        EXPECT_EQ(cut.groups[0].tables, -1);
        EXPECT_EQ(cut.groups[0].forward.size(), std::size_t(whole.count()));
        for (std::size_t g = 1; g < cut.groups.size(); ++g) {
            EXPECT_EQ(cut.groups[g].tables, 0);
            EXPECT_TRUE(cut.groups[g].forward.empty() && cut.groups[g].frame_boxes.empty());
        }
        keep_frames(cut, part);
        PatchScene made = prepare_patch_scene(scene, whole, 0.1f, nullptr, &part);
        for (int joined = 0; joined < 2; ++joined) {
            if (joined) {
                keep_distinct_states(cut);
                keep_distinct_states(made);
                ASSERT_EQ(made.states.of_frame, cut.states.of_frame);
            }
            EXPECT_EQ(made.frames.first, first);
            EXPECT_EQ(made.frames.last, last);
            ASSERT_EQ(made.groups.size(), std::size_t(made.state_count()));
            ASSERT_EQ(cut.groups[0].forward.size(), std::size_t(made.state_count()));
            ASSERT_GT(made.deformed.rows(), 0u);
            expect_same_tables(made, cut);
        }
    }
}
