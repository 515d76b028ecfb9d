// test_lights.cpp — KHR_lights_punctual: point, spot and directional lights against answers in
// closed form (tolerances of 4 standard errors of the rays that carry the direct light), still
// and moving, multi-frame equal to independent, and the loader's checks.
#include <gtest/gtest.h>

#include <cmath>

#include <fstream>
#include <tuple>

#include "support/test_util.h"
#include "support/view_factors.h"
#include "util/error.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

// (the lights below are written in the file's units: kLumensPerWatt candela (lux) per W/sr (W/m^2))

// A dark closed cube room of side 2 reflecting rho, a point light of intensity `i` (W/sr) inside.
GScene lit_room(float rho, float i, glm::vec3 at) {
    GScene s = furnace_room(2.0f, rho, 0.0f);
    GLight l;
    l.name = "bulb";
    l.intensity = i * kLumensPerWatt;
    l.translation = at;
    s.lights.push_back(l);
    return s;
}

double room_mean(const PatchScene& ps, const Solution& sol, int f) {
    double a = 0, b = 0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        a += ps.area[p];
        b += double(ps.area[p]) * double(sol.radiosity_at(f, p, 0));
    }
    return b / a;
}

// A one-frame solve equals frame f of a solve of many (1e-5, relative).
void expect_same_frame(const Solution& alone, const Solution& together, int f) {
    for (std::size_t p = 0; p < alone.patches; ++p)
        ASSERT_NEAR(alone.radiosity_at(0, p, 0), together.radiosity_at(f, p, 0),
                    1e-5 * std::max(1e-3f, std::fabs(alone.radiosity_at(0, p, 0))))
            << "patch " << p;
}

// A unit floor square (rho 0.5) at z = 0 facing up, alone, with one light above its centre.
GScene lit_floor(const GLight& light) {
    GScene s;
    s.materials.push_back({"grey", glm::vec3(0.5f), glm::vec3(0.0f), 1.0f, false});
    GMesh floor;
    floor.name = "floor";
    floor.quad({-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0.5f, 0.5f, 0}, {-0.5f, 0.5f, 0});
    s.meshes.push_back(floor);
    s.lights.push_back(light);
    return s;
}

// The solid angle of a rectangle of half-sides a, b seen from a point at height h above its centre.
double rectangle_solid_angle(double a, double b, double h) {
    return 4.0 * std::asin(a * b / std::sqrt((a * a + h * h) * (b * b + h * h)));
}

}  // namespace

TEST(Lights, PointLightInAClosedRoomGivesTheExactMean) {
    const float rho = 0.5f, intensity = 2.0f;
    const PatchScene ps = prepared(lit_room(rho, intensity, {0.7f, 1.1f, 1.3f}), "l_room.gltf", 0.25f);
    ASSERT_EQ(ps.lights.size(), 1u);
    const Solution sol = run_solve(ps, 1000000);
    // every ray lands on a wall: rho 4 pi I is reflected first, then rho of it again and again
    const double exact = rho * 4.0 * kPi * intensity / ((1.0 - rho) * 24.0);
    const double got = room_mean(ps, sol, 0);
    std::printf("point light in a closed room: mean B %.5f, exact %.5f (%+.2f%%)\n", got, exact,
                100.0 * (got / exact - 1.0));
    EXPECT_NEAR(got / exact, 1.0, 0.01);
}

TEST(Lights, PointLightWithoutFirstShotStillShines) {
    const PatchScene ps = prepared(lit_room(0.5f, 1.0f, {1.0f, 1.0f, 1.0f}), "l_room_nofs.gltf", 0.5f);
    const Solution sol = run_solve(ps, 300000, false, 0.0);
    EXPECT_GT(sol.counts.first_shot_rays, 0u);
    const double exact = 0.5 * 4.0 * kPi / (0.5 * 24.0);
    EXPECT_NEAR(room_mean(ps, sol, 0) / exact, 1.0, 0.02);
}

TEST(Lights, MovingPointLightKeepsTheMeanAndEqualsIndependentFrames) {
    GScene s = lit_room(0.5f, 1.0f, {0.5f, 0.5f, 0.5f});
    s.lights[0].key_times = {0.0f, 4.0f / 24.0f};
    s.lights[0].key_translations = {{0.5f, 0.5f, 0.5f}, {1.5f, 1.4f, 1.2f}};
    const PatchScene ps = prepared(s, "l_moving.gltf", 0.5f);
    ASSERT_EQ(ps.frames.count(), 5);
    ASSERT_TRUE(ps.lights[0].varies);
    const Solution together = run_solve(ps, 300000);
    const Solution apart = run_solve(ps, 300000, true);
    const double exact = 0.5 * 4.0 * kPi / (0.5 * 24.0);
    double worst = 0.0;
    for (std::size_t i = 0; i < together.radiosity.size(); ++i)
        worst = std::max(worst, double(std::fabs(together.radiosity[i] - apart.radiosity[i])) /
                                    std::max(1e-6, double(std::fabs(apart.radiosity[i]))));
    EXPECT_LE(worst, 1e-5);
    // the light's place shows: the wall patches nearest it change from frame to frame
    double change = 0.0;
    for (std::size_t p = 0; p < ps.patch_count(); ++p)
        change = std::max(change, double(std::fabs(together.radiosity_at(0, p, 0) - together.radiosity_at(4, p, 0))));
    EXPECT_GT(change, 0.1 * exact);
    for (int f = 0; f < 5; ++f) EXPECT_NEAR(room_mean(ps, together, f) / exact, 1.0, 0.02) << "frame " << f;
    // a frame solved alone from its own file range equals the same frame solved among the others
    const PatchScene one = prepared(s, "l_moving.gltf", 0.5f, 3, 3);
    const Solution alone = run_solve(one, 300000);
    expect_same_frame(alone, together, 3);
}

// A moving light's rays meet the moving objects at their own frame only (intersect_dynamic's
// given_frame): a light and a box moving apart, every frame equal to its independent solve (a
// ray met at another frame than its own would cast that frame's shadow). (That it skips the
// other frames shows in the first shot's time only: docs/benchmarks.md.)
TEST(Lights, AMovingLightMeetsMovingObjectsAtItsOwnFrame) {
    GScene s = lit_room(0.5f, 1.0f, {0.5f, 0.5f, 1.5f});
    s.lights[0].key_times = {0.0f, 4.0f / 24.0f};
    s.lights[0].key_translations = {{0.5f, 0.5f, 1.5f}, {1.5f, 1.5f, 1.6f}};
    GMesh box;
    box.name = "box";
    box.box({0.7f, 0.7f, 0.4f}, {1.1f, 1.1f, 0.8f});
    box.key_times = {0.0f, 4.0f / 24.0f};
    box.key_translations = {{0.0f, 0.0f, 0.0f}, {0.3f, -0.4f, 0.2f}};
    s.meshes.push_back(box);
    const PatchScene ps = prepared(s, "l_moving_both.gltf", 0.4f);
    ASSERT_EQ(ps.groups.size(), 1u);
    ASSERT_TRUE(ps.lights[0].varies);
    const Solution together = run_solve(ps, 200000);
    const Solution apart = run_solve(ps, 200000, true);
    for (std::size_t i = 0; i < together.radiosity.size(); ++i)
        ASSERT_NEAR(together.radiosity[i], apart.radiosity[i], 1e-5 * std::max(1e-3f, std::fabs(apart.radiosity[i]))) << i;
    EXPECT_GT(together.counts.first_shot_rays, 0u);
}

TEST(Lights, PointSpotAndDirectionalOverAFloor) {
    const double a = 0.5, h = 1.0, rho = 0.5, area = 1.0;
    const double omega = rectangle_solid_angle(a, a, h);
    GLight point;
    point.name = "point";
    point.intensity = 3.0f * kLumensPerWatt;
    point.translation = {0.0f, 0.0f, float(h)};
    GLight spot = point;  // its inner cone holds the whole floor: it lights it as the point does
    spot.name = "spot";
    spot.type = "spot";
    spot.inner_cone = 1.0f;
    spot.outer_cone = 1.2f;
    GLight sun;
    sun.name = "sun";
    sun.type = "directional";
    sun.intensity = 2.0f * kLumensPerWatt;
    sun.translation = {0.0f, 0.0f, 5.0f};
    const std::uint64_t rays = 1000000;
    for (const GLight& light : {point, spot, sun}) {
        const PatchScene ps = prepared(lit_floor(light), "l_floor_" + light.name + ".gltf", 0.25f);
        const Solution sol = run_solve(ps, rays);
        double exact = 0.0, p_hit = 0.0;
        const double intensity = light.intensity / kLumensPerWatt;
        if (light.type == "directional") {
            exact = rho * intensity;  // the floor faces the light: E = intensity
            p_hit = area / (kPi * double(ps.radius) * double(ps.radius));
        } else {
            exact = rho * intensity * omega / area;  // E = I cos / r^2 integrated = I Omega
            const double cone = light.type == "spot" ? 2.0 * kPi * (1.0 - std::cos(1.2)) : 4.0 * kPi;
            p_hit = omega / cone;
        }
        const double got = mesh_radiosity(ps, sol, "floor", 0);
        const double n = double(sol.counts.first_shot_rays);
        const double sigma = std::sqrt((1.0 - p_hit) / (n * p_hit));
        std::printf("%s light over a floor: B %.5f, exact %.5f (%+.2f%%, sigma %.2f%%)\n", light.name.c_str(), got,
                    exact, 100.0 * (got / exact - 1.0), 100.0 * sigma);
        EXPECT_NEAR(got / exact, 1.0, 4.0 * sigma) << light.name;
    }
}

TEST(Lights, BadLightsAreRefusedByName) {
    const std::string base = write_temp(lit_floor(GLight{"lamp"}), "l_bad_base.gltf");
    for (const auto& [field, value, says] :
         std::vector<std::tuple<std::string, std::string, std::string>>{
             {"type", "\"laser\"", "unknown type"},
             {"intensity", "-1", "not negative"},
             {"intensity", "1e39", "at most 1e30"},
             {"type", "\"spot\", \"spot\": {\"innerConeAngle\": 0.8, \"outerConeAngle\": 0.5}", "cone"}}) {
        std::ifstream in(base);
        std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const std::string key = "\"" + field + "\":";
        const auto at = text.find(key, text.find("\"KHR_lights_punctual\""));
        ASSERT_NE(at, std::string::npos);
        const auto end = text.find_first_of(",\n}", at + key.size());
        text = text.substr(0, at + key.size()) + " " + value + text.substr(end);
        const std::string path = temp_path("l_bad.gltf");
        std::ofstream(path) << text;
        try {
            load_gltf_scene(path);
            ADD_FAILURE() << field << " " << value << " was accepted";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find("light 'lamp'"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
        }
    }
}

TEST(Lights, RequiredByTheFileTheyAreRead) {
    const std::string base = write_temp(lit_floor(GLight{"lamp"}), "l_required_base.gltf");
    std::ifstream in(base);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("\"extensionsUsed\"");
    ASSERT_NE(at, std::string::npos);
    text.insert(at, "\"extensionsRequired\": [\"KHR_lights_punctual\"],\n");
    const std::string path = temp_path("l_required.gltf");
    std::ofstream(path) << text;
    std::vector<std::string> warnings;
    const Scene scene = load_gltf_scene(path, &warnings);
    ASSERT_EQ(scene.lights.size(), 1u);
    EXPECT_EQ(scene.lights[0].name, "lamp");
    for (const auto& w : warnings) EXPECT_EQ(w.find("KHR_lights_punctual"), std::string::npos) << w;
}

TEST(Lights, AnimatedIntensityFollowsItsKeysAndEqualsIndependentFrames) {
    // a light fading in over frames 0-4 (KHR_animation_pointer, LINEAR) and a still one
    GScene s = lit_room(0.5f, 1.0f, {0.6f, 0.6f, 0.6f});
    GLight fade = s.lights[0];
    fade.name = "fade";
    fade.translation = {1.4f, 1.3f, 1.2f};
    fade.intensity_times = {0.0f, 4.0f / 24.0f};
    fade.intensity_keys = {0.0f, 2.0f * kLumensPerWatt};
    s.lights.push_back(fade);
    std::vector<std::string> warnings;
    const Scene scene = load_gltf_scene(write_temp(s, "l_fade.gltf"), &warnings);
    for (const auto& w : warnings) EXPECT_EQ(w.find("KHR_animation_pointer"), std::string::npos) << w;
    const PatchScene ps = prepared(s, "l_fade.gltf", 0.5f);
    ASSERT_EQ(ps.frames.count(), 5);
    ASSERT_EQ(ps.lights.size(), 2u);
    EXPECT_FALSE(ps.lights[0].varies);
    EXPECT_TRUE(ps.lights[1].varies);
    const Solution together = run_solve(ps, 400000);
    const Solution apart = run_solve(ps, 400000, true);
    for (std::size_t i = 0; i < together.radiosity.size(); ++i)
        ASSERT_NEAR(together.radiosity[i], apart.radiosity[i], 1e-5 * std::max(1e-3f, std::fabs(apart.radiosity[i])));
    const double per_watt_sr = 0.5 * 4.0 * kPi / (0.5 * 24.0);  // the room's mean B per W/sr inside
    for (int f = 0; f < 5; ++f) {
        const double exact = per_watt_sr * (1.0 + 2.0 * f / 4.0);
        const double got = room_mean(ps, together, f);
        std::printf("fading light, frame %d: mean B %.5f, exact %.5f (%+.2f%%)\n", f, got, exact, 100 * (got / exact - 1));
        EXPECT_NEAR(got / exact, 1.0, 0.01) << "frame " << f;
    }
    // (frame 0 above: the fading light is off, and the room holds the still light's power alone)
    // frame 2 solved alone equals frame 2 solved among the others
    const PatchScene one = prepared(s, "l_fade.gltf", 0.5f, 2, 2);
    const Solution alone = run_solve(one, 400000);
    expect_same_frame(alone, together, 2);
}

TEST(Lights, PointersMflmDoesNotReadAreNamedOnce) {
    GScene s = lit_room(0.5f, 1.0f, {1.0f, 1.0f, 1.0f});
    s.pointer_channels.push_back({"/materials/0/occlusionTexture/strength", {0.0f, 1.0f}, {0, 1}});
    s.pointer_channels.push_back({"/materials/0/occlusionTexture/strength", {0.0f, 2.0f}, {0, 1}});
    std::vector<std::string> warnings;
    const Scene scene = load_gltf_scene(write_temp(s, "l_pointer_unread.gltf"), &warnings);
    int named = 0;
    for (const auto& w : warnings) named += w.find("/materials/0/occlusionTexture/strength") != std::string::npos;
    EXPECT_EQ(named, 1);
    ASSERT_EQ(scene.lights.size(), 1u);
}

TEST(Lights, HardEdgedAndFarAwaySpotsDeliverTheirWholePower) {
    // spots whose cones fall wholly on the floor: B = rho 2 pi I (1 - cos outer) / A exactly in
    // expectation; one hard-edged (inner == outer, as Blender writes a spot without blend), one
    // far outside the lines' sphere (its rays start where they enter it)
    GLight hard;
    hard.name = "hard";
    hard.type = "spot";
    hard.intensity = 2.0f * kLumensPerWatt;
    hard.inner_cone = hard.outer_cone = 0.3f;
    hard.translation = {0.0f, 0.0f, 1.0f};
    GLight far = hard;
    far.name = "far";
    far.inner_cone = 0.0f;
    far.outer_cone = 0.004f;
    far.translation = {0.0f, 0.0f, 60.0f};
    for (const GLight& light : {hard, far}) {
        const PatchScene ps = prepared(lit_floor(light), "l_spot_" + light.name + ".gltf", 0.25f);
        const Solution sol = run_solve(ps, 400000);
        const double cone = 2.0 * kPi * (1.0 - std::cos(double(light.outer_cone)));
        const double flux = light.inner_cone == light.outer_cone
                                ? 2.0 * cone  // (I = 2 W/sr over the whole cone)
                                : 2.0 * 2.0 * kPi * ((1.0 - std::cos(0.0)) + (std::cos(0.0) - std::cos(double(light.outer_cone))) / 3.0);
        const double exact = 0.5 * flux / 1.0;
        const double got = mesh_radiosity(ps, sol, "floor", 0);
        std::printf("%s spot onto a floor: B %.6f, exact %.6f (%+.3f%%)\n", light.name.c_str(), got, exact,
                    100.0 * (got / exact - 1.0));
        EXPECT_NEAR(got / exact, 1.0, 0.01) << light.name;
    }
}

TEST(Lights, ALightDarkAtEveryKeyStillShinesBetweenThem) {
    // intensity 0 -> 2 W/sr while its colour goes 1 -> 0: dark at both keys, I = 0.5 W/sr midway
    GScene s = lit_room(0.5f, 1.0f, {1.0f, 1.0f, 1.0f});
    s.lights[0].intensity_times = {0.0f, 2.0f / 24.0f};
    s.lights[0].intensity_keys = {0.0f, 2.0f * kLumensPerWatt};
    s.pointer_channels.push_back({"/extensions/KHR_lights_punctual/lights/0/color", {0.0f, 2.0f / 24.0f},
                                  {1, 1, 1, 0, 0, 0}, "VEC3"});
    const PatchScene ps = prepared(s, "l_dark_keys.gltf", 0.5f);
    ASSERT_EQ(ps.lights.size(), 1u);
    const Solution sol = run_solve(ps, 300000);
    const double exact = 0.5 * 4.0 * kPi * 0.5 / (0.5 * 24.0);
    EXPECT_EQ(room_mean(ps, sol, 0), 0.0);
    EXPECT_NEAR(room_mean(ps, sol, 1) / exact, 1.0, 0.02);
    EXPECT_EQ(room_mean(ps, sol, 2), 0.0);
}
