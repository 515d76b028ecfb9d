// light_sources.cpp — punctual lights placed per frame; their power and their rays.
#include "engine/light_sources.h"

#include <algorithm>
#include <cmath>

namespace mflm {
namespace {

constexpr float kTwoPi = 6.28318530717958647692f;

// Two unit vectors perpendicular to d and to each other.
void frame_of(const glm::vec3& d, glm::vec3& t, glm::vec3& b) {
    t = std::fabs(d.x) > 0.5f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    t = glm::normalize(glm::cross(t, d));
    b = glm::cross(d, t);
}

// The glTF spec's spot fall-off at cos_theta: 1 inside the inner cone, 0 outside the outer, the
// square of the linear ramp between (a step when the cones are one).
float spot_weight(float cos_theta, float cos_inner, float cos_outer) {
    const float s = std::clamp((cos_theta - cos_outer) / std::max(1e-3f, cos_inner - cos_outer), 0.0f, 1.0f);
    return s * s;
}

glm::vec3 power_of(LightKind kind, glm::vec3 intensity, float cos_inner, float cos_outer, float radius) {
    switch (kind) {
    case LightKind::Point: return 2.0f * kTwoPi * intensity;
    case LightKind::Spot:  // 2 pi I [(1 - cos_i) + (cos_i - cos_o) / 3]
        return kTwoPi * intensity * ((1.0f - cos_inner) + (cos_inner - cos_outer) / 3.0f);
    case LightKind::Directional: return 0.5f * kTwoPi * radius * radius * intensity;
    }
    return glm::vec3(0.0f);
}

double summed(glm::vec3 v) { return double(v.x) + double(v.y) + double(v.z); }

// The times at which light l's channels have keys (and 0): where its greatest power is, for all
// but a cubic spline's overshoot.
std::vector<float> key_times(const Scene& scene, int l) {
    std::vector<float> t{0.0f};
    for (const auto& c : scene.channels)
        if (c.light == l) t.insert(t.end(), c.times.begin(), c.times.end());
    return t;
}

}  // namespace

glm::vec3 LightSource::power(int f, float radius) const {
    const std::size_t i = std::size_t(f);
    return power_of(kind, intensity[i], cos_inner[i], cos_outer[i], radius);
}

MfLine LightSource::ray(int f, const float centre_in[3], float radius, MfRandom& rng, double rays,
                        glm::vec3* carried) const {
    const std::size_t i = std::size_t(f);
    const glm::vec3 centre(centre_in[0], centre_in[1], centre_in[2]);
    const glm::vec3 axis = direction[i];
    glm::vec3 o = position[i], d;
    const float u1 = mf_random_uniform(&rng), u2 = mf_random_uniform(&rng);
    glm::vec3 t, b;
    frame_of(axis, t, b);
    float reach = 2.0f * radius + glm::length(o - centre);
    switch (kind) {
    case LightKind::Point: {  // uniform over the sphere of directions
        const float z = 1.0f - 2.0f * u1, s = std::sqrt(std::max(0.0f, 1.0f - z * z));
        d = glm::vec3(s * std::cos(kTwoPi * u2), s * std::sin(kTwoPi * u2), z);
        *carried = power(f, radius) / float(rays);
        break;
    }
    case LightKind::Spot: {  // uniform over the outer cone, weighted by the fall-off
        const float z = 1.0f - u1 * (1.0f - cos_outer[i]), s = std::sqrt(std::max(0.0f, 1.0f - z * z));
        d = t * (s * std::cos(kTwoPi * u2)) + b * (s * std::sin(kTwoPi * u2)) + axis * z;
        const float cone = kTwoPi * (1.0f - cos_outer[i]);
        *carried = intensity[i] * (spot_weight(z, cos_inner[i], cos_outer[i]) * cone / float(rays));
        break;
    }
    case LightKind::Directional: {  // parallel, from a disc facing the light across the sphere
        const float r = radius * std::sqrt(u1);
        o = centre - axis * radius + t * (r * std::cos(kTwoPi * u2)) + b * (r * std::sin(kTwoPi * u2));
        d = axis;
        reach = 2.0f * radius;
        *carried = power(f, radius) / float(rays);
        break;
    }
    }
    MfLine l;
    for (int a = 0; a < 3; ++a) {
        l.o[a] = o[a];
        l.d[a] = reach * d[a];
    }
    return l;
}

std::vector<LightSource> place_lights(const Scene& scene, const std::vector<float>& times,
                                      const std::vector<std::vector<glm::mat4>>& world, float scale,
                                      float sphere_radius) {
    std::vector<LightSource> out;
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        const int li = scene.nodes[n].light;
        if (li < 0) continue;
        LightSource s;
        s.name = scene.lights[std::size_t(li)].name;
        s.kind = scene.lights[std::size_t(li)].kind;
        for (std::size_t f = 0; f < world.size(); ++f) {
            const glm::mat4& m = world[f][n];
            s.position.push_back(glm::vec3(m[3]));
            const glm::vec3 axis = glm::mat3(m) * glm::vec3(0.0f, 0.0f, -1.0f);
            s.direction.push_back(glm::length(axis) > 0.0f ? glm::normalize(axis) : glm::vec3(0.0f, 0.0f, -1.0f));
            const Light light = scene.light_at(li, times[f]);
            s.intensity.push_back(light.intensity);
            s.cos_inner.push_back(s.kind == LightKind::Spot ? std::cos(light.inner_cone) : 1.0f);
            s.cos_outer.push_back(s.kind == LightKind::Spot ? std::cos(light.outer_cone) : 0.0f);
        }
        for (std::size_t f = 1; f < world.size() && !s.varies; ++f)
            s.varies = glm::length(s.position[f] - s.position[0]) > 1e-6f * scale ||
                       glm::length(s.direction[f] - s.direction[0]) > 1e-6f || s.intensity[f] != s.intensity[0] ||
                       s.cos_inner[f] != s.cos_inner[0] || s.cos_outer[f] != s.cos_outer[0];
        for (float t : key_times(scene, li)) {
            const Light light = scene.light_at(li, t);
            const float ci = s.kind == LightKind::Spot ? std::cos(light.inner_cone) : 1.0f;
            const float co = s.kind == LightKind::Spot ? std::cos(light.outer_cone) : 0.0f;
            s.share_power = std::max(s.share_power, summed(power_of(s.kind, light.intensity, ci, co, sphere_radius)));
        }
        if (s.share_power > 0.0) out.push_back(std::move(s));
    }
    return out;
}

}  // namespace mflm
