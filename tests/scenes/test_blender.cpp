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

// Our EXR frame against a Cycles reference, block by block (B x B pixels, linear radiance): the
// median and 90th percentile of the blocks' relative errors, and the whole image's.
struct BlockErrors {
    std::size_t blocks = 0;
    double median = 0, p90 = 0, whole = 0;
};

BlockErrors against_cycles(const std::string& scene, int frame, const std::string& reference,
                           int width, int height, int B, std::uint64_t lines) {
    SolveJob job;
    job.scene_path = data(scene);
    job.first_frame = frame;
    job.last_frame = frame;
    job.quiet = true;
    job.solve.lines = lines;
    SolveJobResult res = run_solve_job(job);
    const std::string dir = temp_path("b_cycles_" + scene);
    std::filesystem::remove_all(dir);
    RenderJob rj;
    rj.output_dir = dir;
    rj.format = "exr";
    rj.width = width;
    rj.height = height;
    rj.camera = "camera";  // the Blender object's name
    rj.quiet = true;
    run_render_job(res.radani, rj);
    int w, h, rw, rh;
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%04d.exr", frame);
    auto ours = read_image(dir + name, &w, &h);
    auto ref = read_image(data(reference), &rw, &rh);
    EXPECT_EQ(w, rw);
    EXPECT_EQ(h, rh);
    BlockErrors out;
    if (w != rw || h != rh) return out;
    std::vector<double> errors;
    double sum_a = 0, sum_b = 0;
    std::string grid;  // ours / Cycles per block, printed
    for (int by = 0; by + B <= h; by += B, grid += "\n")
        for (int bx = 0; bx + B <= w; bx += B) {
            double a = 0, b = 0;
            for (int y = by; y < by + B; ++y)
                for (int x = bx; x < bx + B; ++x)
                    for (int c = 0; c < 3; ++c) {
                        a += ours[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)];
                        b += ref[(std::size_t(y) * std::size_t(w) + std::size_t(x)) * 3 + std::size_t(c)];
                    }
            sum_a += a;
            sum_b += b;
            char cell[16];
            std::snprintf(cell, sizeof cell, b > 0 ? " %5.2f" : "     -", b > 0 ? a / b : 0.0);
            grid += cell;
            if (b > 0) errors.push_back(std::fabs(a - b) / b);
        }
    EXPECT_FALSE(errors.empty());
    if (errors.empty()) return out;
    std::sort(errors.begin(), errors.end());
    out.blocks = errors.size();
    out.median = errors[errors.size() / 2];
    out.p90 = errors[errors.size() * 9 / 10];
    out.whole = std::fabs(sum_a - sum_b) / sum_b;
    std::printf("%s against Cycles: %zu blocks of %dx%d, median error %.2f%%, 90th percentile "
                "%.2f%%, whole image %.2f%%\n",
                scene.c_str(), out.blocks, B, B, 100 * out.median, 100 * out.p90, 100 * out.whole);
    std::printf("ours / Cycles, block by block:\n%s", grid.c_str());
    return out;
}

}  // namespace

// The Blender room rendered by us against Cycles (data/blender_room_cycles_0020.exr, made by
// data/blender/make_scene.py with diffuse and one-sided emission shaders): block means of 10 x 10
// pixels, same camera as exported by Blender.
TEST(Blender, MatchesCyclesBlockByBlock) {
    const BlockErrors e = against_cycles("blender_room.glb", 20, "blender_room_cycles_0020.exr",
                                         160, 120, 10, 1000000);
    EXPECT_LT(e.median, 0.05);
}

// The Cornell box as a modeller leaves it (data/blender/make_cornell.py): every normal pointing
// out of the box, every material double-sided, the lamp 0.1 mm under the ceiling; Cycles at 2048
// samples (data/blender_cornell_cycles_0012.exr). 16 x 16 blocks of a 128 x 128 frame.
TEST(Blender, CornellWithOutwardNormalsMatchesCycles) {
    const BlockErrors e = against_cycles("blender_cornell.glb", 12,
                                         "blender_cornell_cycles_0012.exr", 128, 128, 16, 2000000);
    EXPECT_LE(e.median, 0.03);
    EXPECT_LE(e.p90, 0.10);
    EXPECT_LE(e.whole, 0.02);
}

// A room as a modeller leaves it (data/blender/make_rug_room.py): walls facing out, everything
// double-sided, a rug 0.5 mm above the floor, a picture frame 1 mm off the wall, a crate sliding
// across the rug; Cycles at 4096 samples (data/blender_rug_room_cycles_0016.exr). 10 x 10 blocks
// of 160 x 120.
TEST(Blender, RugRoomWithNearCoincidentSurfacesMatchesCycles) {
    const BlockErrors e = against_cycles("blender_rug_room.glb", 16,
                                         "blender_rug_room_cycles_0016.exr", 160, 120, 10, 2000000);
    EXPECT_LE(e.median, 0.03);
    EXPECT_LE(e.p90, 0.10);
    EXPECT_LE(e.whole, 0.02);
}

// A room lit by Blender lamps alone (data/blender/make_lamp_room.py): a 100 W point lamp and a
// 300 W spot, exported as KHR_lights_punctual in Blender's "Standard" units (a lamp of P watts
// written as P / (4 pi) x 683 cd), against Cycles at 1024 samples (data/
// blender_lamp_room_cycles_0001.exr): read at 683 lm/W, a Blender watt is a watt. 10 x 10
// blocks of 160 x 120.
TEST(Blender, LampRoomMatchesCycles) {
    const BlockErrors e = against_cycles("blender_lamp_room.glb", 1,
                                         "blender_lamp_room_cycles_0001.exr", 160, 120, 10, 1000000);
    EXPECT_LE(e.median, 0.03);
    EXPECT_LE(e.p90, 0.10);
    EXPECT_LE(e.whole, 0.02);
}

// A room lit by a 25 W point lamp and a ceiling panel fading from strength 6 to 1.5 over frames
// 1-9 (data/blender/make_fade_room.py: keyed LINEAR in Blender, written into the .glb as the
// KHR_animation_pointer channel of its emissiveStrength), against Cycles at 1024 samples at both
// ends of the fade (data/blender_fade_room_cycles_0001.exr, _0009.exr). 10 x 10 blocks of 160 x 120.
TEST(Blender, FadingPanelMatchesCyclesAtEitherEndOfTheFade) {
    for (int frame : {1, 9}) {
        char reference[64];
        std::snprintf(reference, sizeof reference, "blender_fade_room_cycles_%04d.exr", frame);
        const BlockErrors e = against_cycles("blender_fade_room.glb", frame, reference, 160, 120, 10, 1000000);
        EXPECT_LE(e.median, 0.03) << "frame " << frame;
        EXPECT_LE(e.p90, 0.10) << "frame " << frame;
        EXPECT_LE(e.whole, 0.02) << "frame " << frame;
    }
}
