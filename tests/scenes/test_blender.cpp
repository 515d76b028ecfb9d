// test_blender.cpp — files written by Blender 3.4's own glTF exporter (data/blender_room.*,
// made by data/blender/make_scene.py): double-sided materials, KHR_materials_emissive_strength,
// animation starting after t = 0, .glb and .gltf of the same scene.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "io/image_io.h"
#include "pipeline/render_job.h"
#include "pipeline/solve_job.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {
std::string data(const std::string& name) { return std::string(MFLM_DATA_DIR) + "/" + name; }
}  // namespace

TEST(Blender, ExportedSceneLoadsAsMade) {
    for (const char* file : {"blender_room.glb", "blender_room.gltf"}) {
        Scene s = load_gltf_scene(data(file));
        FrameRange fr = default_frames(s, 24.0f);
        EXPECT_EQ(fr.first, 0) << file;
        EXPECT_EQ(fr.last, 40) << file;  // keys at Blender frames 10 and 40
        PatchScene ps = prepare_patch_scene(s, fr, 0.25f);
        ASSERT_EQ(ps.groups.size(), 1u) << file;
        EXPECT_EQ(s.nodes[std::size_t(ps.groups[0].node)].name, "cube");
        std::uint32_t card = 0, lamp = 0;
        for (const auto& m : ps.meshes) {
            if (m.name == "card") card = m.count;
            if (m.name == "lamp") lamp = m.first;
        }
        // the card is double-sided: an even number of patches, the back ones mirror the front
        ASSERT_GT(card, 0u);
        EXPECT_EQ(card % 2, 0u);
        // emission: pi * emissiveFactor * emissiveStrength (5)
        EXPECT_NEAR(ps.emission[lamp].x, 3.14159265f * 5.0f, 1e-4f);
        EXPECT_NEAR(ps.emission[lamp].y, 3.14159265f * 4.5f, 1e-4f);
    }
}

TEST(Blender, GlbAndGltfSolveToTheSameNumbers) {
    SolveOptions o;
    o.lines = 40000;
    std::vector<float> result[2];
    int k = 0;
    for (const char* file : {"blender_room.glb", "blender_room.gltf"}) {
        Scene s = load_gltf_scene(data(file));
        FrameRange fr = default_frames(s, 24.0f);
        fr.last = 12;
        PatchScene ps = prepare_patch_scene(s, fr, 0.25f);
        Solution sol = solve(test_cl(), ps, o);
        result[k++] = sol.radiosity;
        EXPECT_GT(mesh_radiosity(ps, sol, "room", 0), 0.0);
    }
    EXPECT_EQ(result[0], result[1]);
}

// The Blender scene rendered by us against Cycles (data/blender_room_cycles_0020.exr, made by
// data/blender/make_scene.py with diffuse and one-sided emission shaders): block means of 10 x 10
// pixels, linear radiance, same camera as exported by Blender.
TEST(Blender, MatchesCyclesBlockByBlock) {
    SolveJob job;
    job.scene_path = data("blender_room.glb");
    job.first_frame = 20;
    job.last_frame = 20;
    job.quiet = true;
    job.solve.lines = 1000000;
    SolveJobResult res = run_solve_job(job);
    const std::string dir = temp_path("b_cycles");
    std::filesystem::remove_all(dir);
    RenderJob rj;
    rj.output_dir = dir;
    rj.format = "exr";
    rj.width = 160;
    rj.height = 120;
    rj.camera = "camera";  // the Blender object's name
    rj.quiet = true;
    run_render_job(res.radani, rj);
    int w, h, rw, rh;
    auto ours = read_image(dir + "/frame_0020.exr", &w, &h);
    auto ref = read_image(data("blender_room_cycles_0020.exr"), &rw, &rh);
    ASSERT_EQ(w, rw);
    ASSERT_EQ(h, rh);
    const int B = 10;
    std::vector<double> errors;
    for (int by = 0; by + B <= h; by += B)
        for (int bx = 0; bx + B <= w; bx += B) {
            double a = 0, b = 0;
            for (int y = by; y < by + B; ++y)
                for (int x = bx; x < bx + B; ++x)
                    for (int c = 0; c < 3; ++c) {
                        a += ours[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)];
                        b += ref[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)];
                    }
            if (b > 0) errors.push_back(std::fabs(a - b) / b);
        }
    ASSERT_FALSE(errors.empty());
    std::sort(errors.begin(), errors.end());
    const double median = errors[errors.size() / 2];
    const double p90 = errors[errors.size() * 9 / 10];
    std::printf("against Cycles: %zu blocks, median error %.2f%%, 90th percentile %.2f%%\n",
                errors.size(), 100 * median, 100 * p90);
    EXPECT_LT(median, 0.05);
}
