// test_triangle.cpp — the shared watertight line/triangle test: sides, and no leak or double
// count through shared edges and vertices.
#include <gtest/gtest.h>

#include <random>

#include "shared/mflm_shared.h"

using namespace mflm;

namespace {
int hit(const float o[3], const float d[3], const float a[3], const float b[3], const float c[3],
        float* t, int* front) {
    MfLinePrep p = mf_prepare_line(o, d);
    float bary[2];
    return mf_intersect_triangle(&p, a, b, c, t, front, bary);
}
}  // namespace

TEST(Triangle, FrontIsTheCounterClockwiseSide) {
    const float a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0};  // normal +z
    // every axis and sign of the dominant direction, so each shear permutation is covered
    const float dirs[6][3] = {{0.1f, 0.2f, -1}, {0.1f, 0.2f, 1}, {-1, 0.1f, -0.3f},
                              {1, 0.1f, -0.3f}, {0.1f, -1, -0.2f}, {0.1f, 1, -0.2f}};
    for (const auto& d0 : dirs) {
        // a segment crossing z = 0 at (0.25, 0.25) halfway along it
        const float k = 2.0f / std::fabs(d0[2]);
        const float d[3] = {k * d0[0], k * d0[1], k * d0[2]};
        const float o[3] = {0.25f - 0.5f * d[0], 0.25f - 0.5f * d[1], -0.5f * d[2]};
        float t;
        int front;
        ASSERT_TRUE(hit(o, d, a, b, c, &t, &front));
        EXPECT_NEAR(t, 0.5f, 1e-5f);
        EXPECT_EQ(front, d0[2] < 0 ? 1 : 0) << "direction " << d0[0] << " " << d0[1] << " " << d0[2];
    }
}

TEST(Triangle, SegmentEndsBound) {
    const float a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0};
    const float o[3] = {0.2f, 0.2f, 2.0f}, d[3] = {0, 0, -1.0f};  // stops at z = 1
    float t;
    int front;
    EXPECT_FALSE(hit(o, d, a, b, c, &t, &front));
}

// Lines through random points of a shared edge, and through the shared centre vertex of a fan of
// triangles, meet exactly one triangle: nothing leaks, nothing is counted twice.
TEST(Triangle, SharedEdgesAndVerticesCountOnce) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    // a fan of 7 triangles around the origin in a tilted plane
    const int n = 7;
    float ring[n][3];
    for (int k = 0; k < n; ++k) {
        float ang = 6.2831853f * float(k) / n + 0.3f;
        float x = std::cos(ang), y = std::sin(ang);
        ring[k][0] = x;
        ring[k][1] = y;
        ring[k][2] = 0.3f * x - 0.2f * y;
    }
    const float centre[3] = {0, 0, 0};
    int bad = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        // a target on the fan: the centre vertex, or a point on one spoke (a shared edge)
        float target[3] = {0, 0, 0};
        if (trial % 2) {
            int k = trial % n;
            float s = 0.5f * (u(rng) + 1.0f);
            for (int a = 0; a < 3; ++a) target[a] = s * ring[k][a];
        }
        float d[3] = {u(rng), u(rng), u(rng)};
        if (std::fabs(d[0] * 0.3f - d[1] * 0.2f - d[2]) < 0.05f) continue;  // near-grazing
        float o[3] = {target[0] - 5 * d[0], target[1] - 5 * d[1], target[2] - 5 * d[2]};
        float dd[3] = {10 * d[0], 10 * d[1], 10 * d[2]};
        int hits = 0;
        for (int k = 0; k < n; ++k) {
            float t;
            int front;
            hits += hit(o, dd, centre, ring[k], ring[(k + 1) % n], &t, &front);
        }
        bad += hits != 1;
    }
    EXPECT_EQ(bad, 0);
}
