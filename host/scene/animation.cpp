// animation.cpp — sampling animation channels (STEP, LINEAR, CUBICSPLINE): nodes' TRS composed
// into world transforms at a time t, and the lights and materials KHR_animation_pointer animates.
#include <algorithm>
#include <cmath>
#include <tuple>

#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/scene.h"

namespace mflm {
namespace {

glm::quat as_quat(const glm::vec4& v) { return glm::quat(v.w, v.x, v.y, v.z); }

// Value of a channel at time t; keys before the first and after the last hold their value.
glm::vec4 sample(const Channel& c, float t) {
    const std::size_t n = c.times.size();
    const bool cubic = c.interpolation == Interpolation::CubicSpline;
    auto value = [&](std::size_t k) { return cubic ? c.values[3 * k + 1] : c.values[k]; };
    if (n == 1 || t <= c.times.front()) return value(0);
    if (t >= c.times.back()) return value(n - 1);
    std::size_t k = static_cast<std::size_t>(
        std::upper_bound(c.times.begin(), c.times.end(), t) - c.times.begin() - 1);
    const float t0 = c.times[k], t1 = c.times[k + 1];
    const float dt = t1 - t0;
    const float s = dt > 0.0f ? (t - t0) / dt : 0.0f;
    // a held pose (two equal keys; a spline's tangents zero between them) is the key to the bit,
    // so frames at rest are the same frame (engine/frame_states.h), whatever the rounding of a blend
    if (value(k) == value(k + 1) &&
        (!cubic || (c.values[3 * k + 2] == glm::vec4(0.0f) && c.values[3 * (k + 1)] == glm::vec4(0.0f))))
        return value(k);
    switch (c.interpolation) {
        case Interpolation::Step:
            return value(k);
        case Interpolation::Linear:
            if (c.path == Path::Rotation) {
                glm::quat q = glm::slerp(as_quat(value(k)), as_quat(value(k + 1)), s);
                return glm::vec4(q.x, q.y, q.z, q.w);
            }
            return value(k) * (1.0f - s) + value(k + 1) * s;
        case Interpolation::CubicSpline: {
            // glTF 2.0 appendix C: Hermite spline with tangents scaled by the key interval.
            const glm::vec4 p0 = c.values[3 * k + 1], m0 = c.values[3 * k + 2] * dt;
            const glm::vec4 p1 = c.values[3 * (k + 1) + 1], m1 = c.values[3 * (k + 1)] * dt;
            const float s2 = s * s, s3 = s2 * s;
            glm::vec4 v = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * m0 +
                          (-2 * s3 + 3 * s2) * p1 + (s3 - s2) * m1;
            if (c.path == Path::Rotation) {
                float len = glm::length(v);
                if (len > 0.0f) v /= len;
            }
            return v;
        }
    }
    return value(k);
}

}  // namespace

float Scene::duration() const {
    float d = 0.0f;
    for (const auto& c : channels)
        if (!c.times.empty()) d = std::max(d, c.times.back());
    return d;
}

glm::dmat4 Scene::local_matrix(int n, float t) const {
    const Node& node = nodes[static_cast<std::size_t>(n)];
    if (node.matrix) return *node.matrix;
    glm::dvec3 tr = node.translation, sc = node.scale;
    glm::dquat rot = node.rotation;
    for (const auto& c : channels) {
        if (c.node != n || c.path == Path::Weights) continue;  // (weights: deformation.cpp)
        const glm::dvec4 v(sample(c, t));
        switch (c.path) {
            case Path::Translation: tr = glm::dvec3(v); break;
            case Path::Scale: sc = glm::dvec3(v); break;
            case Path::Rotation: rot = glm::normalize(glm::dquat(v.w, v.x, v.y, v.z)); break;
            default: break;  // (a light's channel has no node)
        }
    }
    return glm::translate(glm::dmat4(1.0), tr) * glm::mat4_cast(rot) *
           glm::scale(glm::dmat4(1.0), sc);
}

Light Scene::light_at(int l, float t) const {
    Light light = lights[static_cast<std::size_t>(l)];
    glm::vec3 colour = light.colour;
    float intensity = light.file_intensity;
    for (const auto& c : channels) {
        if (c.light != l) continue;
        const glm::vec4 v = sample(c, t);
        switch (c.path) {
            case Path::LightIntensity: intensity = std::max(0.0f, v.x); break;
            case Path::LightColor: colour = glm::max(glm::vec3(v), glm::vec3(0.0f)); break;
            case Path::LightInnerCone: light.inner_cone = v.x; break;
            case Path::LightOuterCone: light.outer_cone = v.x; break;
            default: break;
        }
    }
    light.outer_cone = std::clamp(light.outer_cone, 1e-6f, 1.5707963f);
    light.inner_cone = std::clamp(light.inner_cone, 0.0f, light.outer_cone);
    light.intensity = colour * (intensity / kLumensPerWatt);
    return light;
}

std::vector<glm::dmat4> Scene::world_matrices_double(float t) const {
    std::vector<glm::dmat4> world(nodes.size(), glm::dmat4(1.0));
    // parents before children: walk from the roots of every tree
    std::vector<int> stack;
    for (std::size_t n = 0; n < nodes.size(); ++n)
        if (nodes[n].parent < 0) stack.push_back(static_cast<int>(n));
    while (!stack.empty()) {
        int n = stack.back();
        stack.pop_back();
        const Node& node = nodes[static_cast<std::size_t>(n)];
        const glm::dmat4 local = local_matrix(n, t);
        world[static_cast<std::size_t>(n)] =
            node.parent < 0 ? local : world[static_cast<std::size_t>(node.parent)] * local;
        for (int c : node.children) stack.push_back(c);
    }
    return world;
}

std::vector<glm::mat4> Scene::world_matrices(float t) const {
    const std::vector<glm::dmat4> wd = world_matrices_double(t);
    std::vector<glm::mat4> world(wd.size());
    for (std::size_t n = 0; n < wd.size(); ++n) {
        glm::dmat4 m = wd[n];
        m[3] -= glm::dvec4(origin, 0.0);
        world[n] = glm::mat4(m);
    }
    return world;
}

glm::vec3 Texture::sample(float u, float v) const {
    if (width <= 0 || height <= 0) return glm::vec3(1.0f);
    auto wrap = [](float x, int n, Wrap w) {
        // texel coordinate of x in [0, n), with the sampler's wrap mode
        float t = x * float(n) - 0.5f;
        int i0 = int(std::floor(t));
        float frac = t - float(i0);
        auto fix = [&](int i) {
            switch (w) {
                case Wrap::Clamp: return std::min(std::max(i, 0), n - 1);
                case Wrap::Mirror: {
                    int period = 2 * n, m = ((i % period) + period) % period;
                    return m < n ? m : period - 1 - m;
                }
                case Wrap::Repeat: break;
            }
            return ((i % n) + n) % n;
        };
        return std::make_tuple(fix(i0), fix(i0 + 1), frac);
    };
    auto [x0, x1, fx] = wrap(u, width, wrap_s);
    auto [y0, y1, fy] = wrap(v, height, wrap_t);
    auto at = [&](int x, int y) {
        const float* p = &rgb[(std::size_t(y) * std::size_t(width) + std::size_t(x)) * 3];
        return glm::vec3(p[0], p[1], p[2]);
    };
    return (at(x0, y0) * (1.0f - fx) + at(x1, y0) * fx) * (1.0f - fy) +
           (at(x0, y1) * (1.0f - fx) + at(x1, y1) * fx) * fy;
}

const Material& Scene::material(int index) const {
    static const Material fallback{"default", glm::vec3(0.8f), glm::vec3(0.0f), false};
    if (index < 0 || static_cast<std::size_t>(index) >= materials.size()) return fallback;
    return materials[static_cast<std::size_t>(index)];
}

void Material::derive() {
    reflectance = base_color * float(1.0 - metallic);
    emission = glm::pi<float>() * emissive * emissive_strength;
}

bool Scene::material_animated(int index) const {
    if (index < 0) return false;
    for (const auto& c : channels)
        if (c.material == index) return true;
    return false;
}

Material Scene::material_at(int index, float t) const {
    Material m = material(index);
    if (!material_animated(index)) return m;
    for (const auto& c : channels) {
        if (c.material != index) continue;
        const glm::vec4 v = sample(c, t);  // (a cubic spline may overshoot the keys: clamped)
        switch (c.path) {
            case Path::MaterialBaseColor: m.base_color = glm::clamp(glm::vec3(v), 0.0f, 1.0f); break;
            case Path::MaterialMetallic: m.metallic = double(std::clamp(v.x, 0.0f, 1.0f)); break;
            case Path::MaterialEmissive: m.emissive = glm::max(glm::vec3(v), glm::vec3(0.0f)); break;
            case Path::MaterialEmissiveStrength: m.emissive_strength = std::max(v.x, 0.0f); break;
            default: break;
        }
    }
    m.derive();
    return m;
}

void Scene::channel_bounds(const Channel& c, glm::vec4& least, glm::vec4& greatest) {
    const std::size_t n = c.times.size();
    if (c.interpolation != Interpolation::CubicSpline) {
        least = greatest = c.values[0];
        for (const glm::vec4& v : c.values) {
            least = glm::min(least, v);
            greatest = glm::max(greatest, v);
        }
        return;
    }
    // Hermite: p(s) = h00 p0 + h01 p1 + dt (h10 m0 + h11 m1), h00 + h01 = 1, |h10|, |h11| <= 4/27
    least = greatest = c.values[1];
    for (std::size_t k = 0; k < n; ++k) {
        least = glm::min(least, c.values[3 * k + 1]);
        greatest = glm::max(greatest, c.values[3 * k + 1]);
        if (k + 1 == n) break;
        const glm::vec4 p0 = c.values[3 * k + 1], p1 = c.values[3 * (k + 1) + 1];
        const glm::vec4 reach = (4.0f / 27.0f) * (c.times[k + 1] - c.times[k]) *
                                (glm::abs(c.values[3 * k + 2]) + glm::abs(c.values[3 * (k + 1)]));
        least = glm::min(least, glm::min(p0, p1) - reach);
        greatest = glm::max(greatest, glm::max(p0, p1) + reach);
    }
}

Material Scene::material_greatest(int index) const {
    Material m = material(index);
    if (!material_animated(index)) return m;
    for (const auto& c : channels) {
        if (c.material != index) continue;
        glm::vec4 lo, hi;
        channel_bounds(c, lo, hi);
        switch (c.path) {
            case Path::MaterialBaseColor: m.base_color = glm::min(glm::max(m.base_color, glm::vec3(hi)), 1.0f); break;
            case Path::MaterialMetallic: m.metallic = std::clamp(std::min(m.metallic, double(lo.x)), 0.0, 1.0); break;
            case Path::MaterialEmissive: m.emissive = glm::max(m.emissive, glm::vec3(hi)); break;
            case Path::MaterialEmissiveStrength: m.emissive_strength = std::max(m.emissive_strength, hi.x); break;
            default: break;
        }
    }
    m.derive();
    return m;
}

}  // namespace mflm
