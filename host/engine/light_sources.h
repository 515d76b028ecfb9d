// light_sources.h — punctual lights (KHR_lights_punctual) as the first shot sees them: placed at
// every frame of the range, each with the power its rays carry and a way to draw a ray. No patch
// carries a punctual light, so only the first shot brings its light into the scene.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"
#include "shared/mflm_shared.h"

namespace mflm {

struct LightSource {
    std::string name;
    LightKind kind = LightKind::Point;
    glm::vec3 intensity{0.0f};  // W/sr (point, spot) or W/m^2 facing it (directional)
    float cos_inner = 1.0f, cos_outer = 0.0f;  // spot
    // per frame of the range, in the engine's coordinates: where it is and where it shines (unit)
    std::vector<glm::vec3> position, direction;
    bool moves = false;  // its place or direction differs between frames

    // The power its rays carry in all, W per channel: a point 4 pi I, a spot what its cone gives
    // (the glTF spec's smooth fall-off from the inner to the outer cone), a directional light
    // what crosses a disc of the scene sphere's radius facing it.
    glm::vec3 power(float sphere_radius) const;
    // A ray from it at frame f (segment o .. o + d, every point of the sphere within reach) and
    // the power it carries when the light's power is split among `rays` rays.
    MfLine ray(int f, const float centre[3], float sphere_radius, MfRandom& rng, double rays,
               glm::vec3* carried) const;
};

// The scene's lights on the nodes shown, at the frames' world matrices (world[f][node]);
// `scale` is the scene's extent (what counts as the same place).
std::vector<LightSource> place_lights(const Scene& scene, const std::vector<std::vector<glm::mat4>>& world,
                                      float scale);

}  // namespace mflm
