// test_animation.cpp — TRS sampling (STEP, LINEAR, CUBICSPLINE) and the node hierarchy.
#include <gtest/gtest.h>

#include "scene/scene.h"

using namespace mflm;

namespace {
Scene one_node(Interpolation ip, std::vector<float> times, std::vector<glm::vec4> values) {
    Scene s;
    s.nodes.resize(1);
    Channel c;
    c.node = 0;
    c.path = Path::Translation;
    c.interpolation = ip;
    c.times = std::move(times);
    c.values = std::move(values);
    s.channels.push_back(c);
    return s;
}
float x_at(const Scene& s, float t) { return s.world_matrices(t)[0][3][0]; }
}  // namespace

TEST(Animation, LinearStepAndClamping) {
    Scene lin = one_node(Interpolation::Linear, {1.0f, 3.0f}, {{0, 0, 0, 0}, {4, 0, 0, 0}});
    EXPECT_FLOAT_EQ(x_at(lin, 0.0f), 0.0f);  // before the first key: its value
    EXPECT_FLOAT_EQ(x_at(lin, 2.0f), 2.0f);
    EXPECT_FLOAT_EQ(x_at(lin, 5.0f), 4.0f);
    EXPECT_FLOAT_EQ(lin.duration(), 3.0f);
    Scene step = one_node(Interpolation::Step, {0.0f, 1.0f}, {{1, 0, 0, 0}, {5, 0, 0, 0}});
    EXPECT_FLOAT_EQ(x_at(step, 0.99f), 1.0f);
    EXPECT_FLOAT_EQ(x_at(step, 1.0f), 5.0f);
}

TEST(Animation, CubicSplineHermite) {
    // keys at 0 and 2, values 0 and 2, tangents 1 (a straight line x = t in Hermite form)
    Scene s = one_node(Interpolation::CubicSpline, {0.0f, 2.0f},
                       {{0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0},
                        {1, 0, 0, 0}, {2, 0, 0, 0}, {0, 0, 0, 0}});
    EXPECT_NEAR(x_at(s, 0.5f), 0.5f, 1e-6f);
    EXPECT_NEAR(x_at(s, 1.5f), 1.5f, 1e-6f);
    // zero tangents: smoothstep between the values
    Scene z = one_node(Interpolation::CubicSpline, {0.0f, 1.0f},
                       {{0, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 0, 0},
                        {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 0, 0, 0}});
    EXPECT_NEAR(x_at(z, 0.25f), 3 * 0.0625f - 2 * 0.015625f, 1e-6f);
}

TEST(Animation, RotationSlerpAndHierarchy) {
    Scene s;
    s.nodes.resize(2);
    s.nodes[0].children = {1};
    s.nodes[1].parent = 0;
    s.nodes[1].translation = glm::vec3(1, 0, 0);
    Channel c;
    c.node = 0;
    c.path = Path::Rotation;
    c.interpolation = Interpolation::Linear;
    c.times = {0.0f, 1.0f};
    // identity to 180 degrees about z: at t = 0.5 a quarter turn
    c.values = {{0, 0, 0, 1}, {0, 0, 1, 0}};
    s.channels.push_back(c);
    glm::mat4 w = s.world_matrices(0.5f)[1];
    EXPECT_NEAR(w[3][0], 0.0f, 1e-6f);
    EXPECT_NEAR(w[3][1], 1.0f, 1e-6f);
}
