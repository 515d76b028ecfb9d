// patch_size.cpp — the default patch size: about 4000 patches over a scene's surface, its skins
// and morphs measured at their greatest shapes.
#include <algorithm>
#include <cmath>

#include "engine/patch_scene.h"
#include "engine/patch_scene_parts.h"

namespace mflm {

namespace {

// f(p) for every triangle of `prim` (its vertices `pos`), p its three corners under `to_world`.
template <class F>
void each_world_triangle(const glm::mat4& to_world, const std::vector<glm::vec3>& pos, const Primitive& prim, F&& f) {
    for (std::size_t k = 0; k + 2 < prim.indices.size(); k += 3) {
        glm::vec3 p[3];
        for (int j = 0; j < 3; ++j) p[j] = glm::vec3(to_world * glm::vec4(pos[prim.indices[k + j]], 1));
        f(p);
    }
}
double triangle_area(const glm::vec3 p[3]) { return 0.5 * double(glm::length(glm::cross(p[1] - p[0], p[2] - p[0]))); }
float longest_edge(const glm::vec3 p[3]) {
    return std::max({glm::length(p[1] - p[0]), glm::length(p[2] - p[1]), glm::length(p[0] - p[2])});
}

}  // namespace

void measure(const Scene& scene, float t, double* area, Bounds* b, std::vector<float>* longest) {
    const std::vector<glm::mat4> world = scene.world_matrices(t);
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        const int mi = scene.nodes[n].mesh;
        if (mi < 0) continue;
        for (const Primitive& prim : scene.meshes[std::size_t(mi)].primitives)
            each_world_triangle(world[n], prim.positions, prim, [&](const glm::vec3* p) {
                if (b)
                    for (int j = 0; j < 3; ++j) b->grow(p[j]);
                if (area) *area += triangle_area(p);
                if (longest) longest->push_back(longest_edge(p));
            });
    }
}

namespace {

// measure's area and longest edges with every posed node in its pose at each of `times`: the
// greatest area over them, and each triangle's greatest longest edge (the cut a deforming mesh
// gets, deforming_mesh.h). The other nodes are measured once.
void measure_posed(const Scene& scene, const std::vector<float>& times, double* area, std::vector<float>* longest) {
    const std::vector<glm::mat4> world = scene.world_matrices(0.0f);  // (as measure)
    double still = 0.0, greatest = 0.0;
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        const int mi = scene.nodes[n].mesh;
        if (mi < 0 || scene.posed(int(n))) continue;
        for (const Primitive& prim : scene.meshes[std::size_t(mi)].primitives)
            each_world_triangle(world[n], prim.positions, prim, [&](const glm::vec3* p) {
                still += triangle_area(p);
                longest->push_back(longest_edge(p));
            });
    }
    const std::size_t first_posed = longest->size();
    for (const float t : times) {
        double a_t = 0.0;
        std::size_t tri = first_posed;
        for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
            const int mi = scene.nodes[n].mesh;
            if (mi < 0 || !scene.posed(int(n))) continue;
            const auto& prims = scene.meshes[std::size_t(mi)].primitives;
            for (std::size_t pi = 0; pi < prims.size(); ++pi)
                each_world_triangle(world[n], scene.posed_positions(int(n), pi, t), prims[pi], [&](const glm::vec3* p) {
                    a_t += triangle_area(p);
                    const float e = longest_edge(p);
                    if (tri == longest->size()) longest->push_back(e);
                    else (*longest)[tri] = std::max((*longest)[tri], e);
                    ++tri;
                });
        }
        greatest = std::max(greatest, a_t);
    }
    *area = still + greatest;
}

// posed_default_patch_size's times
std::vector<float> pose_times(const Scene& scene) {
    std::vector<float> keys;
    for (const Channel& c : scene.channels)
        if (c.node >= 0) keys.insert(keys.end(), c.times.begin(), c.times.end());
    const float d = scene.duration();
    for (int i = 0; i < 64; ++i) keys.push_back(i == 63 ? d : d * float(i) / 63.0f);
    std::sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    constexpr std::size_t kMost = 256;
    if (keys.size() <= kMost) return keys;
    std::vector<float> out;
    for (std::size_t i = 0; i < kMost; ++i) out.push_back(keys[i * (keys.size() - 1) / (kMost - 1)]);
    return out;
}

}  // namespace

float default_patch_size(const Scene& scene, const std::vector<float>& times) {
    double area = 0.0;
    std::vector<float> longest;
    const bool posed = !times.empty() && std::any_of(scene.nodes.begin(), scene.nodes.end(), [&](const Node& n) {
        return scene.posed(int(&n - scene.nodes.data()));
    });
    if (posed) measure_posed(scene, times, &area, &longest);
    else measure(scene, 0.0f, &area, nullptr, &longest);
    if (!(area > 0.0)) return 1.0f;
    // about 4000 patches of equal area; but a triangle is cut by its longest edge, so long thin
    // triangles make far more: grow the size until the cut count stays within bounds
    double l = std::sqrt(area / 4000.0);
    auto planned = [&](double size) {
        double n = 0.0;
        for (float e : longest) {
            const double k = std::max(1.0, std::ceil(double(e) / size));
            n += k * k;
        }
        return n;
    };
    for (int i = 0; i < 60 && planned(l) > kDefaultPatchBudget; ++i) l *= 1.5;
    double p = std::pow(10.0, std::floor(std::log10(l)) - 1.0);
    return static_cast<float>(std::round(l / p) * p);
}

float posed_default_patch_size(const Scene& scene) { return default_patch_size(scene, pose_times(scene)); }

}  // namespace mflm
