// deformation.cpp — a mesh in its pose at a time t: morph targets at the node's animated
// weights, then linear blend skinning by the skin's joints (glTF 2.0, "Skins" and "Morph Targets").
#include <algorithm>
#include <cmath>

#include "scene/scene.h"
#include "util/error.h"

namespace mflm {
namespace {

// A weights channel's value at time t (keys before the first and after the last hold).
std::vector<float> sample_weights(const Channel& c, float t) {
    const std::size_t n = c.times.size(), m = c.targets;
    const bool cubic = c.interpolation == Interpolation::CubicSpline;
    auto value = [&](std::size_t k, std::size_t i) { return cubic ? c.weights[(3 * k + 1) * m + i] : c.weights[k * m + i]; };
    std::vector<float> out(m);
    std::size_t k = 0;
    float s = 0.0f, dt = 0.0f;
    if (n > 1 && t > c.times.front() && t < c.times.back()) {
        k = static_cast<std::size_t>(std::upper_bound(c.times.begin(), c.times.end(), t) - c.times.begin() - 1);
        dt = c.times[k + 1] - c.times[k];
        s = dt > 0.0f ? (t - c.times[k]) / dt : 0.0f;
    } else if (n > 1 && t >= c.times.back()) {
        k = n - 1;
    }
    for (std::size_t i = 0; i < m; ++i) {
        // (a held weight, two equal keys with flat tangents, is the key to the bit: animation.cpp)
        const bool held = k + 1 < n && value(k, i) == value(k + 1, i) &&
                          (!cubic || (c.weights[(3 * k + 2) * m + i] == 0.0f && c.weights[(3 * (k + 1)) * m + i] == 0.0f));
        if (s == 0.0f || c.interpolation == Interpolation::Step || held) {
            out[i] = value(k, i);
        } else if (!cubic) {
            out[i] = value(k, i) * (1.0f - s) + value(k + 1, i) * s;
        } else {  // glTF 2.0 appendix C, as for the other paths
            const float p0 = value(k, i), m0 = c.weights[(3 * k + 2) * m + i] * dt;
            const float p1 = value(k + 1, i), m1 = c.weights[(3 * (k + 1)) * m + i] * dt;
            const float s2 = s * s, s3 = s2 * s;
            out[i] = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
        }
    }
    return out;
}

}  // namespace

bool Scene::posed(int n) const {
    const Node& node = nodes[std::size_t(n)];
    if (node.mesh < 0) return false;
    if (node.skin >= 0) return true;
    for (const auto& c : channels)
        if (c.node == n && c.path == Path::Weights) return true;
    return false;
}

std::vector<float> Scene::morph_weights(int n, float t) const {
    const Node& node = nodes[std::size_t(n)];
    std::vector<float> w = node.mesh >= 0 ? meshes[std::size_t(node.mesh)].weights : std::vector<float>{};
    for (const auto& c : channels) {
        if (c.node != n || c.path != Path::Weights) continue;
        const std::vector<float> v = sample_weights(c, t);
        if (w.size() < v.size()) w.resize(v.size(), 0.0f);
        std::copy(v.begin(), v.end(), w.begin());
    }
    return w;
}

std::vector<glm::vec3> Scene::posed_positions(int n, std::size_t prim_index, float t) const {
    const Node& node = nodes[std::size_t(n)];
    const Mesh& mesh = meshes[std::size_t(node.mesh)];
    const Primitive& prim = mesh.primitives[prim_index];
    std::vector<glm::vec3> out = prim.positions;
    // morph: the positions hold the targets at the mesh's weights; add the difference
    const std::vector<float> w = morph_weights(n, t);
    for (std::size_t k = 0; k < prim.morph_targets.size(); ++k) {
        const float base = k < mesh.weights.size() ? mesh.weights[k] : 0.0f;
        const float dw = (k < w.size() ? w[k] : 0.0f) - base;
        if (dw == 0.0f) continue;
        for (std::size_t v = 0; v < out.size(); ++v) out[v] += dw * prim.morph_targets[k][v];
    }
    if (node.skin < 0 || prim.influences == 0) return out;
    // skin: world = sum_i w_i (W(joint_i) x IBM_i) v, then back into the node's space
    const Skin& skin = skins[std::size_t(node.skin)];
    const std::vector<glm::dmat4> world = world_matrices_double(t);
    const glm::dmat4& to_world = world[std::size_t(n)];
    if (!(std::fabs(glm::determinant(to_world)) > 1e-300))
        throw InputError(path + ": skinned node '" + node.name + "' has a singular transform");
    const glm::dmat4 to_node = glm::inverse(to_world);
    std::vector<glm::dmat4> joint(skin.joints.size());
    for (std::size_t j = 0; j < joint.size(); ++j)
        joint[j] = to_node * world[std::size_t(skin.joints[j])] * skin.inverse_bind[j];
    const std::size_t m = std::size_t(prim.influences);
    for (std::size_t v = 0; v < out.size(); ++v) {
        glm::dvec3 p(0.0);
        double total = 0.0;
        for (std::size_t i = 0; i < m; ++i) {
            const double wi = prim.weights[v * m + i];
            if (wi == 0.0) continue;
            p += wi * glm::dvec3(joint[prim.joints[v * m + i]] * glm::dvec4(glm::dvec3(out[v]), 1.0));
            total += wi;
        }
        // (weights should sum to 1; a vertex of none keeps its place)
        if (total > 0.0) out[v] = glm::vec3(p / total);
    }
    return out;
}

Scene Scene::posed_at(float t) const {
    Scene out = *this;
    for (std::size_t n = 0; n < nodes.size(); ++n) {
        if (!posed(int(n))) continue;
        Mesh m = meshes[std::size_t(nodes[n].mesh)];
        for (std::size_t k = 0; k < m.primitives.size(); ++k) {
            m.primitives[k].positions = posed_positions(int(n), k, t);
            m.primitives[k].morph_targets.clear();
            m.primitives[k].influences = 0;
            m.primitives[k].joints.clear();
            m.primitives[k].weights.clear();
        }
        m.weights.clear();
        out.nodes[n].mesh = int(out.meshes.size());
        out.nodes[n].skin = -1;
        out.meshes.push_back(std::move(m));
    }
    out.channels.erase(std::remove_if(out.channels.begin(), out.channels.end(),
                                      [](const Channel& c) { return c.path == Path::Weights; }),
                       out.channels.end());
    return out;
}

std::vector<int> Scene::deforming_nodes(const std::vector<float>& times, float scale) const {
    std::vector<int> out;
    for (std::size_t n = 0; n < nodes.size() && times.size() > 1; ++n) {
        if (!posed(int(n))) continue;
        const Mesh& mesh = meshes[std::size_t(nodes[n].mesh)];
        bool differs = false;
        for (std::size_t k = 0; k < mesh.primitives.size() && !differs; ++k) {
            const std::vector<glm::vec3> first = posed_positions(int(n), k, times.front());
            for (std::size_t f = 1; f < times.size() && !differs; ++f) {
                const std::vector<glm::vec3> at = posed_positions(int(n), k, times[f]);
                for (std::size_t v = 0; v < at.size() && !differs; ++v)
                    differs = glm::length(at[v] - first[v]) > 1e-6f * scale;
            }
        }
        if (differs) out.push_back(int(n));
    }
    return out;
}

}  // namespace mflm
