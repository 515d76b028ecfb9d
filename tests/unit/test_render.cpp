// test_render.cpp — the rasterizer's coverage, depth order and interpolation; tone map; cameras.
#include <gtest/gtest.h>

#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "render/camera.h"
#include "render/rasterizer.h"
#include "render/tone_map.h"

using namespace mflm;

namespace {
// camera at the origin looking down -Z: a square at z = -1 spanning [-s, s] fills a view of
// half-angle atan(s)
const glm::mat4 kIdentity(1.0f);
const float kFov = 2.0f * std::atan(1.0f);  // 90 degrees

void quad(Rasterizer& r, float z, float s, glm::vec3 c0, glm::vec3 c1) {
    const glm::vec3 p0[3] = {{-s, -s, z}, {s, -s, z}, {s, s, z}};
    const glm::vec3 k0[3] = {c0, c1, c1};
    const glm::vec3 p1[3] = {{-s, -s, z}, {s, s, z}, {-s, s, z}};
    const glm::vec3 k1[3] = {c0, c1, c0};
    r.triangle(p0, k0);
    r.triangle(p1, k1);
}
}  // namespace

TEST(Rasterizer, SharedEdgesCoverEverySampleOnce) {
    // a fan of triangles around an off-centre point covering the whole view: every sample is
    // written exactly once (no holes, no double coverage on shared edges or the centre vertex)
    Rasterizer r(97, 61, 3);
    r.begin(kIdentity, kFov, 0.01f);
    const float z = -1.0f, s = 3.0f;
    const glm::vec3 centre(0.123f, -0.077f, z);
    const glm::vec3 ring[8] = {{-s, -s, z}, {0, -s, z}, {s, -s, z}, {s, 0.3f, z},
                               {s, s, z},   {0, s, z},  {-s, s, z}, {-s, 0.1f, z}};
    const glm::vec3 c[3] = {glm::vec3(1.0f), glm::vec3(1.0f), glm::vec3(1.0f)};
    for (int k = 0; k < 8; ++k) {
        const glm::vec3 p[3] = {centre, ring[k], ring[(k + 1) % 8]};
        r.triangle(p, c);
    }
    const std::size_t samples = std::size_t(97 * 3) * std::size_t(61 * 3);
    EXPECT_EQ(r.covered_samples(), samples);
    EXPECT_EQ(r.sample_writes(), samples);
}

TEST(Rasterizer, NearerSurfaceWinsWhateverTheOrder) {
    for (int order = 0; order < 2; ++order) {
        Rasterizer r(32, 32, 1);
        r.begin(kIdentity, kFov, 0.01f);
        if (order == 0) {
            quad(r, -2.0f, 4.0f, glm::vec3(1, 0, 0), glm::vec3(1, 0, 0));  // far, red
            quad(r, -1.0f, 0.5f, glm::vec3(0, 0, 1), glm::vec3(0, 0, 1));  // near, blue
        } else {
            quad(r, -1.0f, 0.5f, glm::vec3(0, 0, 1), glm::vec3(0, 0, 1));
            quad(r, -2.0f, 4.0f, glm::vec3(1, 0, 0), glm::vec3(1, 0, 0));
        }
        std::vector<float> img;
        r.resolve(img);
        const float* centre = &img[(16 * 32 + 16) * 3];
        const float* corner = &img[(1 * 32 + 1) * 3];
        EXPECT_EQ(centre[2], 1.0f) << "order " << order;
        EXPECT_EQ(centre[0], 0.0f) << "order " << order;
        EXPECT_EQ(corner[0], 1.0f) << "order " << order;
    }
}

TEST(Rasterizer, InterpolationIsLinearAcrossAFacingQuad) {
    Rasterizer r(64, 8, 1);
    r.begin(kIdentity, kFov, 0.01f);
    // the quad spans exactly the view horizontally (aspect 8: x in [-8, 8] at z = -1... use a
    // wide quad): colour goes 0 -> 1 from left to right
    const float z = -1.0f;
    const glm::vec3 p0[3] = {{-8, -1, z}, {8, -1, z}, {8, 1, z}};
    const glm::vec3 p1[3] = {{-8, -1, z}, {8, 1, z}, {-8, 1, z}};
    const glm::vec3 c0[3] = {glm::vec3(0), glm::vec3(1), glm::vec3(1)};
    const glm::vec3 c1[3] = {glm::vec3(0), glm::vec3(1), glm::vec3(0)};
    r.triangle(p0, c0);
    r.triangle(p1, c1);
    std::vector<float> img;
    r.resolve(img);
    for (int x = 0; x < 64; ++x)
        EXPECT_NEAR(img[(4 * 64 + x) * 3], (x + 0.5f) / 64.0f, 1e-4f) << "x " << x;
}

TEST(Rasterizer, NearPlaneClipsInsteadOfWrapping) {
    Rasterizer r(16, 16, 1);
    r.begin(kIdentity, kFov, 0.5f);
    // a floor running from behind the camera to far in front: only the part in front is drawn
    const glm::vec3 p[3] = {{-5, -1, 5}, {5, -1, 5}, {0, -1, -50}};
    const glm::vec3 c[3] = {glm::vec3(1), glm::vec3(1), glm::vec3(1)};
    r.triangle(p, c);
    std::vector<float> img;
    r.resolve(img);
    EXPECT_EQ(img[(15 * 16 + 8) * 3], 1.0f);  // bottom centre: floor
    EXPECT_EQ(img[(0 * 16 + 8) * 3], 0.0f);   // top: nothing
}

// Orthographic: a square of side 1 in a view of height 2 (ymag 1) covers a quarter of a square
// image at any distance, and colour runs linearly across it on the screen.
TEST(Rasterizer, OrthographicSizeDoesNotDependOnDistance) {
    for (float z : {-0.5f, -3.0f, -40.0f}) {
        Rasterizer r(64, 64, 1);
        r.begin_orthographic(kIdentity, 1.0f, 0.0f);
        quad(r, z, 0.5f, glm::vec3(0.0f), glm::vec3(1.0f));
        EXPECT_EQ(r.covered_samples(), 32u * 32u) << "z " << z;
        std::vector<float> img;
        r.resolve(img);
        for (int x = 16; x < 48; ++x)  // the quad's row through the middle: x from -0.5 to 0.5
            EXPECT_NEAR(img[(31 * 64 + x) * 3], (x - 16 + 0.5f) / 32.0f, 0.04f) << "x " << x;
    }
    // the nearer of two overlapping squares wins
    Rasterizer r(16, 16, 1);
    r.begin_orthographic(kIdentity, 1.0f, 0.0f);
    quad(r, -1.0f, 0.9f, glm::vec3(0, 0, 1), glm::vec3(0, 0, 1));
    quad(r, -5.0f, 0.9f, glm::vec3(1, 0, 0), glm::vec3(1, 0, 0));
    std::vector<float> img;
    r.resolve(img);
    EXPECT_EQ(img[(8 * 16 + 8) * 3 + 2], 1.0f);
    EXPECT_EQ(img[(8 * 16 + 8) * 3], 0.0f);
}

TEST(ToneMap, FilmicIsMonotoneAndBounded) {
    float prev = -1.0f;
    for (float x = 0.0f; x < 50.0f; x += 0.01f) {
        float y = filmic(x);
        EXPECT_GE(y, prev);
        EXPECT_LE(y, 1.0f);
        prev = y;
    }
    EXPECT_EQ(filmic(0.0f), 0.0f);
    std::vector<std::uint8_t> out;
    tone_map_srgb8({0.0f, 0.18f, 100.0f}, 1.0f, out);
    EXPECT_EQ(out[0], 0);
    EXPECT_GT(out[1], 90);
    EXPECT_EQ(out[2], 255);
}

TEST(ToneMap, ExposureLeavesOutWhatNothingReached) {
    // a lit inner side (grey B = pi: radiance 1) and, twice its area, unlit outer sides (a closed
    // room's double-sided walls): the exposure maps the lit side to middle grey
    RadiosityAnimation r;
    r.patches.resize(3);
    r.patches[0].area = 1.0f;
    r.patches[1].area = 2.0f;
    r.patches[2].area = 1.0f;
    r.patches[2].emission = glm::vec3(5.0f);  // an emitter: never averaged in
    const float pi = 3.14159265f;
    r.radiosity = {pi, pi, pi, 0.0f, 0.0f, 0.0f, 5.0f, 5.0f, 5.0f,    // frame 0
                   pi, pi, pi, 0.0f, 0.0f, 0.0f, 5.0f, 5.0f, 5.0f};   // frame 1
    r.first_frame = 0;
    r.last_frame = 1;
    EXPECT_NEAR(auto_exposure(r, 0, 1), 0.18f, 1e-4f);
    // a patch dimly lit is averaged in: exp of the area-weighted mean log radiance (1 and 0.01)
    r.radiosity[3] = r.radiosity[4] = r.radiosity[5] = 0.01f * pi;
    EXPECT_NEAR(auto_exposure(r, 0, 0), 0.18f / std::exp((2.0f * std::log(0.01f)) / 3.0f), 1e-3f);
    // nothing lit at all: exposure 1
    for (float& b : r.radiosity) b = 0.0f;
    EXPECT_EQ(auto_exposure(r, 0, 1), 1.0f);
}

TEST(Camera, AnimatedCameraFollowsItsNode) {
    RadiosityAnimation r;
    r.first_frame = 0;
    r.last_frame = 1;
    AnimationCamera c;
    c.name = "cam";
    c.yfov = 0.5f;
    // frame 0 at (1, 2, 3), frame 1 at (4, 5, 6); identity rotation
    for (float t : {1.0f, 4.0f})
        for (float v : {1.0f, 0.0f, 0.0f, t, 0.0f, 1.0f, 0.0f, t + 1, 0.0f, 0.0f, 1.0f, t + 2})
            c.world.push_back(v);
    r.cameras = {c};
    EXPECT_EQ(find_camera(r, ""), 0);
    EXPECT_EQ(find_camera(r, "cam"), 0);
    EXPECT_ANY_THROW(find_camera(r, "other"));
    FrameCamera f0 = frame_camera(r, 0, 0), f1 = frame_camera(r, 0, 1);
    EXPECT_NEAR(glm::length(f0.eye - glm::vec3(1, 2, 3)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(f1.eye - glm::vec3(4, 5, 6)), 0.0f, 1e-6f);
    glm::vec4 origin = f1.view * glm::vec4(4, 5, 6, 1);
    EXPECT_NEAR(glm::length(glm::vec3(origin)), 0.0f, 1e-6f);
    EXPECT_FLOAT_EQ(f0.yfov, 0.5f);
}
