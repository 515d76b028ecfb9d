// test_scenes.cpp — the scene builders of test_scenes.h (their glTF writer: gltf_writer.cpp).
#include "support/test_scenes.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace mflm::testing {

void GMesh::triangle(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    auto base = static_cast<std::uint32_t>(positions.size());
    positions.insert(positions.end(), {a, b, c});
    indices.insert(indices.end(), {base, base + 1, base + 2});
}

void GMesh::quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
    auto base = static_cast<std::uint32_t>(positions.size());
    positions.insert(positions.end(), {a, b, c, d});
    indices.insert(indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

void GMesh::quad_facing(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d, glm::vec3 toward) {
    glm::vec3 n = glm::cross(b - a, c - a);
    if (glm::dot(n, toward - a) >= 0.0f)
        quad(a, b, c, d);
    else
        quad(a, d, c, b);
}

void GMesh::box(glm::vec3 lo, glm::vec3 hi, bool inward) {
    glm::vec3 c[8];
    for (int i = 0; i < 8; ++i)
        c[i] = glm::vec3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
    // outward counter-clockwise faces
    const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                         {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : f) {
        if (inward)
            quad(c[q[0]], c[q[3]], c[q[2]], c[q[1]]);
        else
            quad(c[q[0]], c[q[1]], c[q[2]], c[q[3]]);
    }
}

GScene furnished_room(int triangles) {
    GScene s;
    s.materials.push_back({"walls", glm::vec3(0.7f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"light", glm::vec3(0.0f), glm::vec3(5.0f), 1.0f, false});
    s.materials.push_back({"wood", glm::vec3(0.55f, 0.4f, 0.25f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"fabric", glm::vec3(0.3f, 0.35f, 0.6f), glm::vec3(0.0f), 1.0f, false});
    GMesh room;
    room.name = "room";
    room.box({0, 0, 0}, {10, 3, 8}, true);
    s.meshes.push_back(room);
    GMesh light;
    light.name = "light";
    light.material = 1;
    light.quad_facing({4, 2.99f, 3}, {6, 2.99f, 3}, {6, 2.99f, 5}, {4, 2.99f, 5}, {5, 0, 4});
    s.meshes.push_back(light);
    // tables and shelves: boxes on a grid
    GMesh boxes;
    boxes.name = "furniture";
    boxes.material = 2;
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 4; ++j) {
            const glm::vec3 lo(1.0f + 1.8f * i, 0.0f, 0.8f + 1.8f * j);
            boxes.box(lo, lo + glm::vec3(0.9f, 0.4f + 0.15f * float((i + j) % 4), 0.7f));
        }
    s.meshes.push_back(boxes);
    // the rest in tessellated spheres resting on the boxes (shared vertices, as exporters write)
    const int used = 12 + 2 + 12 * 20;
    const int spheres = 20;
    const int stacks = std::max(2, int(std::sqrt(double(std::max(0, triangles - used)) / spheres / 4.0)));
    const int slices = 2 * stacks;
    GMesh balls;
    balls.name = "objects";
    balls.material = 3;
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 4; ++j) {
            const float h = 0.4f + 0.15f * float((i + j) % 4);
            const glm::vec3 c(1.45f + 1.8f * i, h + 0.3f, 1.15f + 1.8f * j);
            const auto base = static_cast<std::uint32_t>(balls.positions.size());
            for (int a = 0; a <= stacks; ++a)
                for (int b = 0; b < slices; ++b) {
                    const float th = float(M_PI) * float(a) / float(stacks);
                    const float ph = 2.0f * float(M_PI) * float(b) / float(slices);
                    balls.positions.push_back(
                        c + 0.3f * glm::vec3(std::sin(th) * std::cos(ph), std::cos(th),
                                             std::sin(th) * std::sin(ph)));
                }
            auto v = [&](int a, int b) { return base + std::uint32_t(a * slices + (b % slices)); };
            for (int a = 0; a < stacks; ++a)
                for (int b = 0; b < slices; ++b) {
                    // outward counter-clockwise (seen from outside)
                    if (a > 0) balls.indices.insert(balls.indices.end(), {v(a, b), v(a, b + 1), v(a + 1, b)});
                    if (a + 1 < stacks)
                        balls.indices.insert(balls.indices.end(), {v(a, b + 1), v(a + 1, b + 1), v(a + 1, b)});
                }
        }
    s.meshes.push_back(balls);
    return s;
}

GScene furnace_room(float side, float rho, float le) {
    GScene s;
    s.materials.push_back({"furnace", glm::vec3(rho), glm::vec3(le), 1.0f, false});
    GMesh room;
    room.name = "room";
    room.box(glm::vec3(0.0f), glm::vec3(side), true);
    s.meshes.push_back(room);
    return s;
}

GScene parallel_squares(float dist, float rho_receiver, float le) {
    GScene s;
    s.materials.push_back({"light", glm::vec3(0.0f), glm::vec3(le), 1.0f, false});
    s.materials.push_back({"grey", glm::vec3(rho_receiver), glm::vec3(0.0f), 1.0f, false});
    GMesh em, rc;
    em.name = "emitter";
    em.material = 0;  // at z = dist, facing down
    em.quad({0, 0, dist}, {0, 1, dist}, {1, 1, dist}, {1, 0, dist});
    rc.name = "receiver";
    rc.material = 1;  // at z = 0, facing up
    rc.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    s.meshes = {em, rc};
    return s;
}

GScene perpendicular_squares(float rho_receiver, float le) {
    GScene s;
    s.materials.push_back({"light", glm::vec3(0.0f), glm::vec3(le), 1.0f, false});
    s.materials.push_back({"grey", glm::vec3(rho_receiver), glm::vec3(0.0f), 1.0f, false});
    GMesh em, rc;
    em.name = "emitter";  // plane x = 0, facing +x
    em.material = 0;
    em.quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1});
    rc.name = "receiver";  // plane z = 0, facing +z
    rc.material = 1;
    rc.quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    s.meshes = {em, rc};
    return s;
}

GScene sliding_plate(int frames) {
    GScene s = parallel_squares(1.0f, 0.5f, 1.0f);
    s.materials.push_back({"black", glm::vec3(0.0f), glm::vec3(0.0f), 1.0f, true});
    GMesh plate;
    plate.name = "plate";
    plate.material = 2;  // double-sided 1.2 x 1.2 plate halfway, covering the receiver at frame 0
    plate.quad({-0.1f, -0.1f, 0.5f}, {1.1f, -0.1f, 0.5f}, {1.1f, 1.1f, 0.5f}, {-0.1f, 1.1f, 0.5f});
    const float last = float(frames - 1) / 24.0f;
    plate.key_times = {0.0f, last > 0.0f ? last : 1.0f};
    plate.key_translations = {glm::vec3(0.0f), glm::vec3(2.0f, 0.0f, 0.0f)};
    s.meshes.push_back(plate);
    return s;
}

GScene test1_room_skinned(int frames) {
    GScene s = test1_room(frames);
    GMesh& arrow = s.meshes.back();
    arrow.bend_pivot = glm::vec3(-0.1f, 0.0f, 0.0f);
    for (const glm::vec3& p : arrow.positions)  // the tail behind the pivot turns, blended over 0.4
        arrow.joint1_weight.push_back(std::clamp((0.1f - p.x) / 0.4f, 0.0f, 1.0f));
    const float last = arrow.key_times.back();
    arrow.key_times = {0.0f, 0.25f * last, 0.75f * last, last};
    arrow.key_translations = {arrow.key_translations[0], glm::mix(arrow.key_translations[0], arrow.key_translations[1], 0.25f),
                              glm::mix(arrow.key_translations[0], arrow.key_translations[1], 0.75f), arrow.key_translations[1]};
    arrow.bend_angles = {0.0f, 0.5236f, -0.5236f, 0.0f};
    return s;
}

GScene test1_room(int frames) {
    GScene s;
    s.materials.push_back({"wall", glm::vec3(0.7f, 0.68f, 0.62f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"floor", glm::vec3(0.45f, 0.35f, 0.25f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"furniture", glm::vec3(0.55f, 0.5f, 0.45f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"light", glm::vec3(0.8f), glm::vec3(8.0f), 1.0f, false});
    s.materials.push_back({"arrow", glm::vec3(0.8f, 0.15f, 0.1f), glm::vec3(0.0f), 1.0f, false});
    GMesh room;
    room.name = "room";
    room.material = 0;
    room.box(glm::vec3(0.0f), glm::vec3(10.0f, 8.0f, 4.0f), true);  // 6 polygons
    s.meshes.push_back(room);
    GMesh floor_tiles;
    floor_tiles.name = "rug";
    floor_tiles.material = 1;  // a tiled rug: 10 x 10 quads just above the floor
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j) {
            float x0 = 2.0f + 0.6f * i, y0 = 1.0f + 0.6f * j, z = 0.01f;
            floor_tiles.quad({x0, y0, z}, {x0 + 0.6f, y0, z}, {x0 + 0.6f, y0 + 0.6f, z},
                             {x0, y0 + 0.6f, z});
        }
    s.meshes.push_back(floor_tiles);  // 100 polygons
    GMesh furniture;
    furniture.name = "furniture";
    furniture.material = 2;
    // shelves along two walls: 2 walls x 6 columns x 6 boxes = 72 boxes (432 polygons)
    for (int wall = 0; wall < 2; ++wall)
        for (int c = 0; c < 6; ++c)
            for (int r = 0; r < 6; ++r) {
                float x0 = 0.5f + 1.5f * c, y0 = wall ? 7.4f : 0.1f;
                glm::vec3 lo(x0, y0, 0.2f + 0.6f * r), hi(x0 + 1.2f, y0 + 0.5f, 0.2f + 0.6f * r + 0.08f);
                furniture.box(lo, hi);
            }
    // tables with four legs: 8 tables x 5 boxes = 40 boxes (240 polygons)
    for (int t = 0; t < 8; ++t) {
        float x0 = 1.0f + 2.2f * (t % 4), y0 = t < 4 ? 1.6f : 4.6f;
        furniture.box({x0, y0, 0.72f}, {x0 + 1.4f, y0 + 0.9f, 0.78f});
        for (int l = 0; l < 4; ++l) {
            float lx = x0 + (l & 1 ? 1.3f : 0.05f), ly = y0 + (l & 2 ? 0.8f : 0.05f);
            furniture.box({lx, ly, 0.0f}, {lx + 0.05f, ly + 0.05f, 0.72f});
        }
    }
    // chairs: 16 chairs x 6 boxes = 96 boxes (576 polygons)
    for (int c = 0; c < 16; ++c) {
        int t = c / 2;
        float x0 = 1.2f + 2.2f * (t % 4) + (c % 2) * 0.6f, y0 = (t < 4 ? 1.6f : 4.6f) - 0.55f;
        furniture.box({x0, y0, 0.42f}, {x0 + 0.45f, y0 + 0.45f, 0.46f});
        furniture.box({x0, y0, 0.46f}, {x0 + 0.45f, y0 + 0.04f, 0.9f});
        for (int l = 0; l < 4; ++l) {
            float lx = x0 + (l & 1 ? 0.41f : 0.0f), ly = y0 + (l & 2 ? 0.41f : 0.0f);
            furniture.box({lx, ly, 0.0f}, {lx + 0.04f, ly + 0.04f, 0.42f});
        }
    }
    s.meshes.push_back(furniture);
    GMesh light;
    light.name = "light";
    light.material = 3;  // two ceiling panels facing down: 2 + 2 x 4 sides... 2 polygons
    light.quad({3.0f, 3.0f, 3.99f}, {3.0f, 5.0f, 3.99f}, {4.5f, 5.0f, 3.99f}, {4.5f, 3.0f, 3.99f});
    light.quad({5.5f, 3.0f, 3.99f}, {5.5f, 5.0f, 3.99f}, {7.0f, 5.0f, 3.99f}, {7.0f, 3.0f, 3.99f});
    s.meshes.push_back(light);
    // total so far: 6 + 100 + 432 + 240 + 576 + 2 = 1356; 16 wall panels bring it to 1372
    GMesh panels;
    panels.name = "panels";
    panels.material = 0;
    for (int p = 0; p < 16; ++p) {
        float y0 = 0.5f + 0.45f * p;
        panels.quad({9.99f, y0, 1.0f}, {9.99f, y0 + 0.4f, 1.0f}, {9.99f, y0 + 0.4f, 3.0f},
                    {9.99f, y0, 3.0f});
    }
    s.meshes.push_back(panels);

    // the arrow: an octagonal shaft (8 quads, two 8-triangle caps), an 8-sided head (8 + 8
    // triangles) and 4 fins: 44 polygons, pointing along +x
    GMesh arrow;
    arrow.name = "arrow";
    arrow.material = 4;
    const float pi = 3.14159265f;
    auto ring = [&](float x, float r, int k) {
        float a = 2.0f * pi * float(k) / 8.0f;
        return glm::vec3(x, r * std::cos(a), r * std::sin(a));
    };
    for (int k = 0; k < 8; ++k) {
        arrow.quad(ring(-0.8f, 0.08f, k), ring(-0.8f, 0.08f, k + 1), ring(0.3f, 0.08f, k + 1),
                   ring(0.3f, 0.08f, k));
        arrow.triangle(glm::vec3(-0.8f, 0, 0), ring(-0.8f, 0.08f, k + 1), ring(-0.8f, 0.08f, k));
        arrow.triangle(glm::vec3(0.3f, 0, 0), ring(0.3f, 0.2f, k), ring(0.3f, 0.2f, k + 1));
        arrow.triangle(glm::vec3(0.8f, 0, 0), ring(0.3f, 0.2f, k + 1), ring(0.3f, 0.2f, k));
        arrow.triangle(glm::vec3(0.3f, 0, 0), ring(0.3f, 0.08f, k + 1), ring(0.3f, 0.08f, k));
    }
    for (int f = 0; f < 4; ++f) {
        glm::vec3 dir = ring(0.0f, 1.0f, 2 * f);
        arrow.quad(glm::vec3(-0.8f, 0, 0) + 0.08f * dir, glm::vec3(-0.5f, 0, 0) + 0.08f * dir,
                   glm::vec3(-0.6f, 0, 0) + 0.25f * dir, glm::vec3(-0.85f, 0, 0) + 0.25f * dir);
    }
    // 8 + 8 + 8 + 8 + 8 + 4 = 44 polygons
    const float last = float(frames - 1) / 24.0f;
    arrow.key_times = {0.0f, last > 0.0f ? last : 1.0f};
    arrow.key_translations = {glm::vec3(1.5f, 3.2f, 2.2f), glm::vec3(8.5f, 3.8f, 2.0f)};
    s.meshes.push_back(arrow);
    return s;
}

GScene cornell_box(int frames) {
    GScene s;
    // reflectances and light as in the usual renderings of the Cornell box (light radiance
    // (17, 12, 4) W/(m^2 sr), written as a factor and KHR_materials_emissive_strength)
    s.materials.push_back({"white", glm::vec3(0.725f, 0.71f, 0.68f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"red", glm::vec3(0.63f, 0.065f, 0.05f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"green", glm::vec3(0.14f, 0.45f, 0.091f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"light", glm::vec3(0.78f), glm::vec3(1.0f, 12.0f / 17.0f, 4.0f / 17.0f), 17.0f, false});
    const float mm = 0.001f;
    auto P = [&](float x, float y, float z) { return glm::vec3(x, y, z) * mm; };
    const glm::vec3 inside = P(278, 274, 280);
    GMesh room, left, right, light, short_block, tall_block;
    room.name = "room";  // floor, ceiling, back wall
    room.material = 0;
    room.quad_facing(P(552.8f, 0, 0), P(0, 0, 0), P(0, 0, 559.2f), P(549.6f, 0, 559.2f), inside);
    room.quad_facing(P(556, 548.8f, 0), P(556, 548.8f, 559.2f), P(0, 548.8f, 559.2f), P(0, 548.8f, 0), inside);
    room.quad_facing(P(549.6f, 0, 559.2f), P(0, 0, 559.2f), P(0, 548.8f, 559.2f), P(556, 548.8f, 559.2f), inside);
    left.name = "red_wall";
    left.material = 1;
    left.quad_facing(P(552.8f, 0, 0), P(549.6f, 0, 559.2f), P(556, 548.8f, 559.2f), P(556, 548.8f, 0), inside);
    right.name = "green_wall";
    right.material = 2;
    right.quad_facing(P(0, 0, 559.2f), P(0, 0, 0), P(0, 548.8f, 0), P(0, 548.8f, 559.2f), inside);
    light.name = "light";  // a hair below the ceiling, facing down
    light.material = 3;
    light.quad_facing(P(343, 548.7f, 227), P(343, 548.7f, 332), P(213, 548.7f, 332), P(213, 548.7f, 227), P(278, 0, 280));
    auto block = [&](GMesh& m, const float top[4][2], float h) {
        glm::vec3 c(0.0f);
        for (int k = 0; k < 4; ++k) c += P(top[k][0], h * 0.5f, top[k][1]) * 0.25f;
        const glm::vec3 out_far = c + glm::vec3(0, 10, 0);
        m.quad_facing(P(top[0][0], h, top[0][1]), P(top[1][0], h, top[1][1]), P(top[2][0], h, top[2][1]),
                      P(top[3][0], h, top[3][1]), out_far);
        for (int k = 0; k < 4; ++k) {
            const float* a = top[k];
            const float* b = top[(k + 1) % 4];
            glm::vec3 mid = 0.5f * (P(a[0], 0, a[1]) + P(b[0], 0, b[1]));
            glm::vec3 away = mid + 10.0f * (mid - glm::vec3(c.x, 0, c.z));
            away.y = h * 0.5f * mm;
            m.quad_facing(P(a[0], 0, a[1]), P(b[0], 0, b[1]), P(b[0], h, b[1]), P(a[0], h, a[1]), away);
        }
    };
    const float short_top[4][2] = {{130, 65}, {82, 225}, {240, 272}, {290, 114}};
    const float tall_top[4][2] = {{423, 247}, {265, 296}, {314, 456}, {472, 406}};
    short_block.name = "short_block";
    short_block.material = 0;
    block(short_block, short_top, 165);
    tall_block.name = "tall_block";
    tall_block.material = 0;
    block(tall_block, tall_top, 330);
    const float last = float(std::max(frames - 1, 1)) / 24.0f;
    short_block.key_times = {0.0f, last};
    short_block.key_translations = {glm::vec3(0.0f), glm::vec3(-0.06f, 0.0f, -0.05f)};
    s.meshes = {room, left, right, light, short_block, tall_block};
    GCamera cam;
    cam.name = "camera";
    cam.yfov = 2.0f * std::atan(0.0125f / 0.035f);  // the published 35 mm lens, 25 mm film
    cam.aspect = 1.0f;
    cam.rotation = glm::vec4(0.0f, 1.0f, 0.0f, 0.0f);  // turned to look down +Z
    cam.translation = glm::vec3(0.278f, 0.273f, -0.8f);
    cam.key_times = {0.0f, last};
    cam.key_translations = {glm::vec3(0.278f, 0.273f, -0.8f), glm::vec3(0.2f, 0.3f, -0.62f)};
    s.cameras.push_back(cam);
    return s;
}

GScene test2_plane(float motion_ratio, int frames) {
    GScene s;
    s.materials.push_back({"wall", glm::vec3(0.7f, 0.7f, 0.66f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"furniture", glm::vec3(0.5f, 0.45f, 0.4f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"light", glm::vec3(0.8f), glm::vec3(6.0f), 1.0f, false});
    s.materials.push_back({"plane", glm::vec3(0.2f, 0.3f, 0.7f), glm::vec3(0.0f), 1.0f, false});
    GMesh room;
    room.name = "hall";
    room.material = 0;
    room.box(glm::vec3(0.0f), glm::vec3(20.0f, 16.0f, 6.0f), true);  // 6
    s.meshes.push_back(room);
    GMesh lights;
    lights.name = "lights";
    lights.material = 2;  // 4 ceiling panels
    for (int i = 0; i < 4; ++i) {
        float x0 = 3.0f + 4.0f * i;
        lights.quad({x0, 6.0f, 5.99f}, {x0, 10.0f, 5.99f}, {x0 + 1.5f, 10.0f, 5.99f}, {x0 + 1.5f, 6.0f, 5.99f});
    }
    s.meshes.push_back(lights);
    GMesh furniture;
    furniture.name = "furniture";
    furniture.material = 1;  // 611 boxes of 6 faces = 3666 polygons, on a grid of the floor
    int boxes = 0;
    for (int j = 0; j < 26 && boxes < 611; ++j)
        for (int i = 0; i < 24 && boxes < 611; ++i, ++boxes) {
            float x0 = 0.5f + 0.8f * i, y0 = 0.5f + 0.58f * j;
            float h = 0.3f + 0.25f * float((i * 7 + j * 3) % 5);
            furniture.box({x0, y0, 0.0f}, {x0 + 0.45f, y0 + 0.35f, h});
        }
    s.meshes.push_back(furniture);
    // 6 + 4 + 3666 = 3676 static polygons; 4 more wall panels make 3680
    GMesh panels;
    panels.name = "panels";
    panels.material = 0;
    for (int p = 0; p < 4; ++p) {
        float y0 = 2.0f + 3.0f * p;
        panels.quad({19.99f, y0, 2.0f}, {19.99f, y0 + 2.0f, 2.0f}, {19.99f, y0 + 2.0f, 4.0f}, {19.99f, y0, 4.0f});
    }
    s.meshes.push_back(panels);
    // the plane: a fuselage of 12 sides x 8 segments (96 quads), 2 wings and a tail of 30 quads
    GMesh plane;
    plane.name = "plane";
    plane.material = 3;
    const float pi = 3.14159265f;
    auto ring = [&](float x, float r, int k) {
        float a = 2.0f * pi * float(k) / 12.0f;
        return glm::vec3(x, r * std::cos(a), r * std::sin(a));
    };
    for (int seg = 0; seg < 8; ++seg) {
        float xa = -0.8f + 0.2f * seg, xb = xa + 0.2f;
        float ra = 0.12f * std::sin(pi * (0.1f + 0.8f * seg / 8.0f)), rb = 0.12f * std::sin(pi * (0.1f + 0.8f * (seg + 1) / 8.0f));
        for (int k = 0; k < 12; ++k) plane.quad(ring(xa, ra, k), ring(xb, rb, k), ring(xb, rb, k + 1), ring(xa, ra, k + 1));
    }
    for (int w = 0; w < 15; ++w) {  // wings: 15 strips each side, top and bottom not needed
        float x0 = -0.1f + 0.02f * w;
        plane.quad({x0, -0.9f, 0.0f}, {x0 + 0.02f, -0.9f, 0.0f}, {x0 + 0.02f, 0.9f, 0.0f}, {x0, 0.9f, 0.0f});
        plane.quad({x0, -0.9f, 0.0f}, {x0, 0.9f, 0.0f}, {x0 + 0.02f, 0.9f, 0.0f}, {x0 + 0.02f, -0.9f, 0.0f});
    }
    // 96 + 30 = 126 polygons
    const float last = float(std::max(frames - 1, 1)) / 24.0f;
    plane.key_times = {0.0f, last};
    // the displacement s (14, 10, 2): the swept box of the plane (1.6 x 1.8 x 0.24) over the room's
    // box (20 x 16 x 6) gives A_d / A; bisection on s
    auto area = [](glm::vec3 d) { return 2.0f * (d.x * d.y + d.y * d.z + d.z * d.x); };
    const glm::vec3 dir(14.0f, 10.0f, 2.0f), body(1.6f, 1.8f, 0.24f);
    const float scene_area = area(glm::vec3(20.0f, 16.0f, 6.0f));
    float lo = 0.0f, hi = 1.0f;
    for (int it = 0; it < 60; ++it) {
        float m = 0.5f * (lo + hi);
        (area(body + m * dir) / scene_area < motion_ratio ? lo : hi) = m;
    }
    const glm::vec3 mid(10.0f, 8.0f, 3.5f), half = 0.5f * lo * dir;
    plane.key_translations = {mid - half, mid + half};
    s.meshes.push_back(plane);
    return s;
}

GScene test3_cubes(int moving, int frames) {
    GScene s;
    s.materials.push_back({"wall", glm::vec3(0.7f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"cube", glm::vec3(0.6f, 0.5f, 0.3f), glm::vec3(0.0f), 1.0f, false});
    s.materials.push_back({"light", glm::vec3(0.8f), glm::vec3(5.0f), 1.0f, false});
    GMesh room;
    room.name = "room";
    room.material = 0;
    room.box(glm::vec3(0.0f), glm::vec3(8.0f, 8.0f, 4.0f), true);
    s.meshes.push_back(room);
    const float last = float(std::max(frames - 1, 1)) / 24.0f;
    for (int c = 0; c < 14; ++c) {
        GMesh cube;
        cube.name = "cube" + std::to_string(c);
        // the last cube is the light: an emitting cube hanging under the ceiling
        cube.material = c == 13 ? 2 : 1;
        const float x0 = 1.0f + 1.5f * float(c % 4), y0 = 1.0f + 1.5f * float(c / 4);
        const float z0 = c == 13 ? 3.4f : 0.3f + 0.2f * float(c % 3);
        cube.box({x0, y0, z0}, {x0 + 0.5f, y0 + 0.5f, z0 + 0.5f});
        if (c < moving) {
            const float a = 0.7f * float(c);
            cube.key_times = {0.0f, last};
            cube.key_translations = {glm::vec3(0.0f), glm::vec3(0.8f * std::cos(a), 0.8f * std::sin(a), 0.3f)};
        }
        s.meshes.push_back(cube);
    }
    return s;
}

GScene test1_sequence(int frames) {
    GScene s = test1_room(frames);
    const GMesh arrow = s.meshes.back();
    const float last = float(std::max(frames - 1, 1)) / 24.0f;
    GMesh a2 = arrow, a3 = arrow;
    a2.name = "arrow2";
    a2.key_times = {0.0f, 0.5f * last, last};
    a2.key_translations = {glm::vec3(8.5f, 6.5f, 1.2f), glm::vec3(5.0f, 6.0f, 3.0f),
                           glm::vec3(1.5f, 5.5f, 1.5f)};
    a3.name = "arrow3";
    a3.key_times = {0.0f, last};
    a3.key_translations = {glm::vec3(2.0f, 1.2f, 3.2f), glm::vec3(8.0f, 2.2f, 2.6f)};
    s.meshes.push_back(a2);
    s.meshes.push_back(a3);
    return s;
}

}  // namespace mflm::testing
