// test_materials.cpp — materials animated by KHR_animation_pointer (baseColorFactor,
// metallicFactor, emissiveFactor, emissiveStrength): closed rooms whose answer is known at every
// frame, multi-frame equal to independent, and the loader's checks.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "support/test_util.h"
#include "util/error.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;

// area-weighted mean radiosity of every patch at frame f, channel c
double scene_mean(const PatchScene& ps, const Solution& sol, int f, int c = 0) {
    double a = 0, b = 0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        a += ps.area[p];
        b += double(ps.area[p]) * double(sol.radiosity_at(f, p, c));
    }
    return b / a;
}

// A closed cube room of side 2 (material 0) whose ceiling is a panel of its own (material 1).
GScene panel_room(float rho, float panel_le) {
    GScene s;
    s.materials.push_back({"walls", glm::vec3(rho), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"panel", glm::vec3(rho), glm::vec3(panel_le), 1.0f, false});
    const glm::vec3 in(1.0f);
    GMesh room, panel;
    room.name = "room";
    room.quad_facing({0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, in);
    room.quad_facing({0, 0, 0}, {0, 2, 0}, {0, 2, 2}, {0, 0, 2}, in);
    room.quad_facing({2, 0, 0}, {2, 2, 0}, {2, 2, 2}, {2, 0, 2}, in);
    room.quad_facing({0, 0, 0}, {2, 0, 0}, {2, 0, 2}, {0, 0, 2}, in);
    room.quad_facing({0, 2, 0}, {2, 2, 0}, {2, 2, 2}, {0, 2, 2}, in);
    panel.name = "panel";
    panel.material = 1;
    panel.quad_facing({0, 0, 2}, {2, 0, 2}, {2, 2, 2}, {0, 2, 2}, in);
    s.meshes = {room, panel};
    return s;
}

}  // namespace

TEST(Materials, AFadedRoomFollowsItsEmissionAtEveryFrame) {
    // a closed furnace (every face emits and reflects rho) fading in over frames 0-4:
    // B = pi le(f) / (1 - rho) exactly
    const float rho = 0.5f;
    GScene s = furnace_room(2.0f, rho, 0.0f);
    s.pointer_channels.push_back({"/materials/0/emissiveFactor", {0.0f, 4.0f / 24.0f}, {0, 0, 0, 1, 1, 1}, "VEC3"});
    std::vector<std::string> warnings;
    const Scene scene = load_gltf_scene(write_temp(s, "m_fade.gltf"), &warnings);
    for (const auto& w : warnings) EXPECT_EQ(w.find("KHR_animation_pointer"), std::string::npos) << w;
    ASSERT_TRUE(scene.material_animated(0));
    const PatchScene ps = prepared(s, "m_fade.gltf", 0.5f);
    ASSERT_EQ(ps.frames.count(), 5);
    EXPECT_EQ(ps.material_frames.rows(), ps.patch_count());
    const Solution together = run_solve(ps, 200000);
    for (int f = 0; f < 5; ++f) {
        const double exact = kPi * (f / 4.0) / (1.0 - rho);
        const double got = scene_mean(ps, together, f);
        std::printf("faded room, frame %d: mean B %.5f, exact %.5f\n", f, got, exact);
        if (f == 0) EXPECT_EQ(got, 0.0);
        else EXPECT_NEAR(got / exact, 1.0, 0.01) << "frame " << f;
    }
    expect_same_radiosity(together, run_solve(ps, 200000, true), "multi-frame against independent");
    // the emission carried by the global lines, without the first shot, under both rules
    for (TransferRule rule : {TransferRule::MultiPath, TransferRule::Jacobi}) {
        const Solution lines_only = run_solve(ps, 200000, false, 0.0, rule);
        for (int f = 1; f < 5; ++f)
            EXPECT_NEAR(scene_mean(ps, lines_only, f) / (kPi * (f / 4.0) / (1.0 - rho)), 1.0, 0.01)
                << transfer_rule_name(rule) << " without the first shot, frame " << f;
    }
    const PatchScene one = prepared(s, "m_fade.gltf", 0.5f, 3, 3);
    const Solution alone = run_solve(one, 200000);
    for (std::size_t p = 0; p < ps.patch_count(); ++p)
        ASSERT_NEAR(alone.radiosity_at(0, p, 0), together.radiosity_at(3, p, 0),
                    1e-5 * std::fabs(alone.radiosity_at(0, p, 0)))
            << "patch " << p;
}

// A box moving through a dark closed room (both reflecting rho) while its emission fades in:
// its exit travels on the global lines frame by frame, and all the light it gives stays in the
// room: sum B A = sum E A / (1 - rho) at every frame.
TEST(Materials, AMovingEmitterFadingInKeepsTheRoomsBalance) {
    const float rho = 0.5f;
    GScene s = furnace_room(2.0f, rho, 0.0f);
    s.materials.push_back({"lamp", glm::vec3(rho), glm::vec3(0.0f), 1.0f, false});
    GMesh box;
    box.name = "box";
    box.material = 1;
    box.box({0.6f, 0.6f, 0.6f}, {1.0f, 1.0f, 1.0f});
    box.key_times = {0.0f, 4.0f / 24.0f};
    box.key_translations = {{0.0f, 0.0f, 0.0f}, {0.5f, 0.3f, 0.2f}};
    s.meshes.push_back(box);
    s.pointer_channels.push_back({"/materials/1/emissiveFactor", {0.0f, 4.0f / 24.0f}, {0, 0, 0, 1, 1, 1}, "VEC3"});
    const PatchScene ps = prepared(s, "m_moving_fade.gltf", 0.25f);
    ASSERT_EQ(ps.groups.size(), 1u);
    for (TransferRule rule : {TransferRule::MultiPath, TransferRule::Jacobi}) {
        const Solution sol = run_solve(ps, 300000, false, 1.0, rule);
        for (int f = 1; f < 5; ++f) {
            double ba = 0.0, ea = 0.0;
            for (std::size_t p = 0; p < ps.patch_count(); ++p) {
                ba += double(ps.area[p]) * double(sol.radiosity_at(f, p, 0));
                ea += double(ps.area[p]) * double(ps.emission_at(p, f).x);
            }
            EXPECT_NEAR(ba / (ea / (1.0 - rho)), 1.0, 0.01) << transfer_rule_name(rule) << ", frame " << f;
        }
    }
}

// (Jacobi's iterations stop on the power received over every frame solved together, so a frame
// may take a bounce more or less than alone: its frames equal their independent solves to 1e-4,
// the multi-path rule's to 1e-5.)
TEST(Materials, AnAnimatedBaseColourReflectsFrameByFrame) {
    // a closed furnace of constant emission whose base colour turns from blue to red:
    // B_c = pi le / (1 - rho_c(f)) in each channel, under both transfer rules
    GScene s = furnace_room(2.0f, 0.5f, 0.3f);
    s.pointer_channels.push_back({"/materials/0/pbrMetallicRoughness/baseColorFactor", {0.0f, 2.0f / 24.0f},
                                  {0.2f, 0.5f, 0.7f, 1.0f, 0.7f, 0.5f, 0.2f, 1.0f}, "VEC4"});
    const PatchScene ps = prepared(s, "m_colour.gltf", 0.5f);
    ASSERT_EQ(ps.frames.count(), 3);
    for (TransferRule rule : {TransferRule::MultiPath, TransferRule::Jacobi}) {
        const Solution sol = run_solve(ps, 200000, false, 1.0, rule);
        for (int f = 0; f < 3; ++f)
            for (int c = 0; c < 3; ++c) {
                const double rho_f = 0.2 + 0.5 * f / 2.0, rho = c == 0 ? rho_f : c == 1 ? 0.5 : 0.9 - rho_f;
                const double exact = kPi * 0.3 / (1.0 - rho);
                const double got = scene_mean(ps, sol, f, c);
                EXPECT_NEAR(got / exact, 1.0, 0.01)
                    << transfer_rule_name(rule) << ", frame " << f << ", channel " << c << ": " << got << " against " << exact;
            }
        expect_same_radiosity(sol, run_solve(ps, 200000, true, 1.0, rule), transfer_rule_name(rule),
                               rule == TransferRule::Jacobi ? 1e-4 : 1e-5);
    }
}

TEST(Materials, APanelSwitchedOffLeavesTheLampsPowerAlone) {
    // a closed room lit by a point lamp (I W/sr) and a ceiling panel whose emissiveStrength steps
    // from 1 to 0 at frame 2: sum B A = (E A_panel + rho 4 pi I) / (1 - rho) while it shines,
    // then the lamp's alone
    const float rho = 0.5f, i = 1.0f, le = 0.2f;
    GScene s = panel_room(rho, le);
    GLight lamp;
    lamp.name = "lamp";
    lamp.intensity = i * kLumensPerWatt;
    lamp.translation = {0.7f, 1.1f, 0.9f};
    s.lights.push_back(lamp);
    GPointerChannel off{"/materials/1/extensions/KHR_materials_emissive_strength/emissiveStrength",
                        {0.0f, 2.0f / 24.0f, 3.0f / 24.0f}, {1.0f, 0.0f, 0.0f}};
    off.interpolation = "STEP";
    s.pointer_channels.push_back(off);
    const PatchScene ps = prepared(s, "m_switch.gltf", 0.25f);
    ASSERT_EQ(ps.frames.count(), 4);
    const Solution sol = run_solve(ps, 400000);
    const double area = 24.0, panel = 4.0;
    for (int f = 0; f < 4; ++f) {
        const double e = f < 2 ? kPi * le : 0.0;
        const double exact = (e * panel + rho * 4.0 * kPi * i) / (1.0 - rho) / area;
        const double got = scene_mean(ps, sol, f);
        std::printf("panel %s, frame %d: mean B %.5f, exact %.5f\n", f < 2 ? "on" : "off", f, got, exact);
        EXPECT_NEAR(got / exact, 1.0, 0.01) << "frame " << f;
    }
    EXPECT_EQ(sol.radiosity_at(2, ps.meshes[1].first, 0), sol.radiosity_at(3, ps.meshes[1].first, 0));
}

TEST(Materials, EveryFrameEqualsItsIndependentSolve) {
    // walls changing colour and metalness, a static panel fading (shot first), a moving box
    // fading (its emission on the global lines), under every way of carrying the light
    // (a frame solved alone, as --frames F, makes the box still: it is then meshed and shot as
    // a static emitter, another estimate; the frame alone is compared in the faded room above)
    GScene s = panel_room(0.6f, 0.3f);
    s.materials.push_back({"box", glm::vec3(0.4f), glm::vec3(0.5f), 1.0f, false});
    GMesh box;
    box.name = "box";
    box.material = 2;
    box.box({0.6f, 0.6f, 0.3f}, {1.0f, 1.0f, 0.7f});
    box.key_times = {0.0f, 4.0f / 24.0f};
    box.key_translations = {{0.0f, 0.0f, 0.0f}, {0.5f, 0.3f, 0.4f}};
    s.meshes.push_back(box);
    s.pointer_channels.push_back({"/materials/0/pbrMetallicRoughness/baseColorFactor", {0.0f, 4.0f / 24.0f},
                                  {0.3f, 0.6f, 0.9f, 1.0f, 0.9f, 0.6f, 0.3f, 1.0f}, "VEC4"});
    s.pointer_channels.push_back({"/materials/0/pbrMetallicRoughness/metallicFactor", {1.0f / 24.0f, 3.0f / 24.0f}, {0.0f, 0.5f}});
    s.pointer_channels.push_back({"/materials/1/emissiveFactor", {0.0f, 4.0f / 24.0f}, {0.3f, 0.3f, 0.3f, 0.0f, 0.1f, 0.2f}, "VEC3"});
    s.pointer_channels.push_back({"/materials/2/emissiveFactor", {0.0f, 4.0f / 24.0f}, {0.0f, 0.0f, 0.0f, 1.0f, 0.5f, 0.2f}, "VEC3"});
    const PatchScene ps = prepared(s, "m_identity.gltf", 0.4f);
    ASSERT_EQ(ps.frames.count(), 5);
    ASSERT_EQ(ps.groups.size(), 1u);
    struct Way {
        const char* name;
        double first_shot;
        TransferRule rule;
    };
    for (const Way& w : {Way{"multi-path", 1.0, TransferRule::MultiPath}, Way{"no first shot", 0.0, TransferRule::MultiPath},
                         Way{"jacobi", 1.0, TransferRule::Jacobi}}) {
        const Solution together = run_solve(ps, 100000, false, w.first_shot, w.rule);
        expect_same_radiosity(together, run_solve(ps, 100000, true, w.first_shot, w.rule), w.name,
                               w.rule == TransferRule::Jacobi ? 1e-4 : 1e-5);
        // the walls are lit differently at every frame
        EXPECT_NE(mesh_radiosity(ps, together, "room", 0), mesh_radiosity(ps, together, "room", 4)) << w.name;
    }
}

TEST(Materials, MaterialAtClampsASplineAndGreatestBoundsEveryFrame) {
    // a cubic spline whose tangents overshoot [0, 1] between its keys
    GScene s = furnace_room(2.0f, 0.5f, 0.1f);
    GPointerChannel c{"/materials/0/pbrMetallicRoughness/baseColorFactor", {0.0f, 1.0f},
                      {0, 0, 0, 0, 0.1f, 0.1f, 0.1f, 1, 9, 9, 9, 0,
                       -9, -9, -9, 0, 0.9f, 0.9f, 0.9f, 1, 0, 0, 0, 0}, "VEC4"};
    c.interpolation = "CUBICSPLINE";
    s.pointer_channels.push_back(c);
    s.pointer_channels.push_back({"/materials/0/emissiveFactor", {0.0f, 1.0f}, {0.1f, 0.1f, 0.1f, 0.4f, 0.0f, 0.2f}, "VEC3"});
    // metallic keyed 1 and 1, its tangents dipping it to 0.904 between: the patch reflects there
    GPointerChannel metal{"/materials/0/pbrMetallicRoughness/metallicFactor", {0.0f, 1.0f}, {0, 1, 1, 1, 1, 0}};
    metal.interpolation = "CUBICSPLINE";
    s.pointer_channels.push_back(metal);
    const Scene scene = load_gltf_scene(write_temp(s, "m_spline.gltf"));
    const Material greatest = scene.material_greatest(0);
    bool overshot = false;
    for (int k = 0; k <= 100; ++k) {
        const Material m = scene.material_at(0, k / 100.0f);
        for (int a = 0; a < 3; ++a) {
            EXPECT_GE(m.reflectance[a], 0.0f);
            EXPECT_LE(m.reflectance[a], 1.0f);
            EXPECT_LE(m.reflectance[a], greatest.reflectance[a]);
            EXPECT_LE(m.emission[a], greatest.emission[a]);
        }
        overshot |= m.base_color.x == 1.0f;
    }
    EXPECT_TRUE(overshot);
    EXPECT_GT(scene.material_at(0, 0.79f).reflectance.x, 0.05f);
    EXPECT_EQ(scene.material_at(0, 1.0f).reflectance.x, 0.0f);  // metallic 1 at the keys
    EXPECT_FLOAT_EQ(scene.material_at(0, 0.5f).emission.x, float(kPi) * 0.25f);
}

TEST(Materials, TheLoaderRefusesWhatAMaterialCannotTake) {
    auto refused = [](GPointerChannel c, const char* says) {
        GScene s = furnace_room(2.0f, 0.5f, 0.1f);
        s.pointer_channels.push_back(std::move(c));
        try {
            load_gltf_scene(write_temp(s, "m_refused.gltf"));
            ADD_FAILURE() << says << ": accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
        }
    };
    refused({"/materials/0/pbrMetallicRoughness/baseColorFactor", {0.0f, 1.0f}, {0, 0, 0, 1, 1.5f, 1, 1, 1}, "VEC4"},
            "must lie in [0, 1]");
    refused({"/materials/0/pbrMetallicRoughness/metallicFactor", {0.0f, 1.0f}, {0.0f, -0.5f}}, "must lie in [0, 1]");
    refused({"/materials/0/emissiveFactor", {0.0f, 1.0f}, {0, 0, 0, 1, -1, 1}, "VEC3"}, "must be >= 0");
    refused({"/materials/0/emissiveFactor", {0.0f, 1.0f}, {0, 0, 0, 1, NAN, 1}, "VEC3"}, "NaN");
    refused({"/materials/0/emissiveFactor", {0.0f, 1.0f}, {0, 0, 0, 1, 1e20f, 1}, "VEC3"}, "out of range");
    refused({"/materials/3/emissiveFactor", {0.0f, 1.0f}, {0, 0, 0, 1, 1, 1}, "VEC3"}, "names no material");
    refused({"/materials/0/emissiveFactor", {0.0f, 1.0f}, {0.0f, 1.0f}}, "animation 0 channel 0");
}

TEST(Materials, KhrAnimationPointerMayBeRequired) {
    GScene s = furnace_room(2.0f, 0.5f, 0.0f);
    s.pointer_channels.push_back({"/materials/0/emissiveFactor", {0.0f, 1.0f}, {0, 0, 0, 1, 1, 1}, "VEC3"});
    s.pointer_channels.push_back({"/nodes/0/translation", {0.0f, 1.0f}, {0, 0, 0, 1, 0, 0}, "VEC3"});  // a node's, too
    const std::string path = write_temp(s, "m_required.gltf");
    std::ifstream in(path);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("\"extensionsUsed\"");
    ASSERT_NE(at, std::string::npos);
    text.insert(at, "\"extensionsRequired\": [\"KHR_animation_pointer\"],\n");
    std::ofstream(path) << text;
    const Scene scene = load_gltf_scene(path);
    EXPECT_TRUE(scene.material_animated(0));
    EXPECT_FLOAT_EQ(scene.material_at(0, 0.5f).emission.y, float(kPi) * 0.5f);
    EXPECT_FLOAT_EQ(scene.world_matrices(0.5f)[0][3].x, 0.5f);
}

// A solve of animated materials stopped inside or between chains and resumed from its
// checkpoint gives the uninterrupted numbers (the animated emitters' exit is part of the
// counters' per-frame exit, saved with them).
TEST(Materials, ResumingGivesTheUninterruptedResult) {
    GScene s = panel_room(0.6f, 0.3f);
    s.pointer_channels.push_back({"/materials/1/emissiveFactor", {0.0f, 3.0f / 24.0f}, {0.3f, 0.3f, 0.3f, 0.0f, 0.1f, 0.2f}, "VEC3"});
    s.pointer_channels.push_back({"/materials/0/pbrMetallicRoughness/baseColorFactor", {0.0f, 3.0f / 24.0f},
                                  {0.3f, 0.6f, 0.9f, 1.0f, 0.9f, 0.6f, 0.3f, 1.0f}, "VEC4"});
    for (double first_shot : {1.0, 0.0}) {
        const PatchScene ps = prepared(s, "m_resume.gltf", 0.5f);
        SolveOptions o;
        o.lines = 500000;  // four chains of 125k
        o.error_batches = 4;
        o.first_shot = first_shot;
        const auto [whole, between, inside] = solve_keeping_checkpoints(ps, o);
        ASSERT_EQ(between.size(), 1u);
        ASSERT_EQ(inside.size(), 1u);
        for (const SolverCheckpoint* cp : {&between[0], &inside[0]}) {
            o.resume = cp;
            EXPECT_EQ(solve(test_cl(), ps, o).radiosity, whole.radiosity)
                << (cp->in_chain ? "inside" : "between") << ", first shot " << first_shot;
        }
    }
}
