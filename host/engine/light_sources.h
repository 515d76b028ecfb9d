// light_sources.h — punctual lights (KHR_lights_punctual) as the first shot sees them: placed,
// and with their intensity and cones (KHR_animation_pointer), at every frame of the range, each
// with the power its rays carry and a way to draw a ray. No patch carries a punctual light, so
// only the first shot brings its light into the scene.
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
    // per frame of the range (per state once cut: engine/frame_states.h), in the engine's coordinates: where it is and where it shines (unit),
    // its intensity (W/sr for points and spots, W/m^2 facing it for directional lights) and, for
    // a spot, its cones as versines (1 - cos, exact for the narrowest cones)
    std::vector<glm::vec3> position, direction, intensity;
    std::vector<float> vers_inner, vers_outer;
    bool varies = false;  // differs between frames: shot at every frame apart
    // what sets its share of the first shot's rays, whichever frames are solved: its greatest
    // power over the whole animation (W, channels summed)
    double share_power = 0.0;

    // The power its rays carry in all at frame f, W per channel: a point 4 pi I, a spot what its
    // cone gives (the glTF spec's smooth fall-off from the inner to the outer cone), a directional
    // light what crosses a disc of the scene sphere's radius facing it.
    glm::vec3 power(int f, float sphere_radius) const;
    // A ray from it at frame f (segment o .. o + d across the sphere: from a light outside it,
    // from where it enters; empty when it misses) and the power it carries, its frame's power
    // split among `rays` rays.
    MfLine ray(int f, const float centre[3], float sphere_radius, MfRandom& rng, double rays,
               glm::vec3* carried) const;
};

// The scene's lights on the nodes shown, at the frames' times and world matrices (world[f][node]);
// sphere_radius is the lines' sphere's.
std::vector<LightSource> place_lights(const Scene& scene, const std::vector<float>& times,
                                      const std::vector<std::vector<glm::mat4>>& world, float sphere_radius);

}  // namespace mflm
