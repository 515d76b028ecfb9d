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

// 1 - cos(angle), kept accurate for the narrowest cones (a float cosine of 0.004 rad has lost a
// percent of it).
float versine(float angle) {
    const double s = std::sin(0.5 * double(angle));
    return static_cast<float>(2.0 * s * s);
}

// The glTF spec's spot fall-off at an angle of versine v from its axis: 1 inside the inner cone,
// 0 outside the outer, the square of the linear ramp in the cosine between (a step when the
// cones are one). vi, vo: the cones' versines.
float spot_weight(float v, float vi, float vo) {
    if (!(vo > vi)) return v <= vo ? 1.0f : 0.0f;
    const float s = std::clamp((vo - v) / (vo - vi), 0.0f, 1.0f);
    return s * s;
}

// A ray from outside the sphere starts where it enters it (so that the tolerances measured along
// the segment stay those of the scene's size); one that misses it gets an empty segment.
void enter_sphere(glm::vec3& o, const glm::vec3& d, const glm::vec3& centre, float radius, float& reach) {
    const glm::vec3 oc = o - centre;
    const float c = glm::dot(oc, oc) - radius * radius;
    if (!(c > 0.0f)) return;  // inside
    const float b = glm::dot(oc, d), disc = b * b - c;
    if (b >= 0.0f || disc < 0.0f) {  // leaving, or passing by
        reach = 0.0f;
        return;
    }
    o = o + d * (-b - std::sqrt(disc));
    reach = 2.0f * radius;
}

glm::vec3 power_of(LightKind kind, glm::vec3 intensity, float vi, float vo, float radius) {
    switch (kind) {
    case LightKind::Point: return 2.0f * kTwoPi * intensity;
    case LightKind::Spot:  // 2 pi I [(1 - cos_i) + (cos_i - cos_o) / 3]
        return kTwoPi * intensity * (vi + (vo - vi) / 3.0f);
    case LightKind::Directional: return 0.5f * kTwoPi * radius * radius * intensity;
    }
    return glm::vec3(0.0f);
}

double summed(glm::vec3 v) { return double(v.x) + double(v.y) + double(v.z); }

// No less than light l's greatest power over the animation, whichever frames are solved: its
// greatest intensity, colour (per channel) and cones, each over the file's value and every time
// (Scene::channel_bounds).
double greatest_power(const Scene& scene, int l, float radius) {
    const Light& base = scene.lights[std::size_t(l)];
    float intensity = base.file_intensity, inner = base.inner_cone, outer = base.outer_cone;
    glm::vec3 colour = base.colour;
    for (const auto& c : scene.channels) {
        if (c.light != l) continue;
        glm::vec4 lo, hi;
        Scene::channel_bounds(c, lo, hi);
        if (c.path == Path::LightIntensity) intensity = std::max(intensity, hi.x);
        if (c.path == Path::LightColor) colour = glm::max(colour, glm::vec3(hi));
        if (c.path == Path::LightInnerCone) inner = std::max(inner, hi.x);
        if (c.path == Path::LightOuterCone) outer = std::max(outer, hi.x);
    }
    outer = std::clamp(outer, 1e-6f, 1.5707963f);
    inner = std::clamp(inner, 0.0f, outer);
    const bool spot = base.kind == LightKind::Spot;
    return summed(power_of(base.kind, colour * (intensity / kLumensPerWatt), spot ? versine(inner) : 0.0f,
                           spot ? versine(outer) : 1.0f, radius));
}

}  // namespace

glm::vec3 LightSource::power(int f, float radius) const {
    const std::size_t i = std::size_t(f);
    return power_of(kind, intensity[i], vers_inner[i], vers_outer[i], radius);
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
    float reach = 2.0f * radius;
    switch (kind) {
    case LightKind::Point: {  // uniform over the sphere of directions
        const float z = 1.0f - 2.0f * u1, s = std::sqrt(std::max(0.0f, 1.0f - z * z));
        d = glm::vec3(s * std::cos(kTwoPi * u2), s * std::sin(kTwoPi * u2), z);
        *carried = power(f, radius) / float(rays);
        enter_sphere(o, d, centre, radius, reach);
        break;
    }
    case LightKind::Spot: {  // uniform over the outer cone, weighted by the fall-off
        const float v = u1 * vers_outer[i];  // 1 - cos of the ray's angle from the axis
        const float s = std::sqrt(std::max(0.0f, v * (2.0f - v)));
        d = t * (s * std::cos(kTwoPi * u2)) + b * (s * std::sin(kTwoPi * u2)) + axis * (1.0f - v);
        const float cone = kTwoPi * vers_outer[i];
        *carried = intensity[i] * (spot_weight(v, vers_inner[i], vers_outer[i]) * cone / float(rays));
        enter_sphere(o, d, centre, radius, reach);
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
                                      const std::vector<std::vector<glm::mat4>>& world, float sphere_radius) {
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
            s.vers_inner.push_back(s.kind == LightKind::Spot ? versine(light.inner_cone) : 0.0f);
            s.vers_outer.push_back(s.kind == LightKind::Spot ? versine(light.outer_cone) : 1.0f);
        }
        // to the bit: a still light's rays are drawn from its pose (light_stream), and a frame
        // solved alone must draw the same
        for (std::size_t f = 1; f < world.size() && !s.varies; ++f)
            s.varies = s.position[f] != s.position[0] || s.direction[f] != s.direction[0] ||
                       s.intensity[f] != s.intensity[0] || s.vers_inner[f] != s.vers_inner[0] ||
                       s.vers_outer[f] != s.vers_outer[0];
        s.share_power = greatest_power(scene, li, sphere_radius);
        if (s.share_power > 0.0 && std::isfinite(s.share_power)) out.push_back(std::move(s));
    }
    return out;
}

}  // namespace mflm
