// vertex_radiosity.h — radiosity at patch corners for Gouraud shading: the area-weighted mean of
// the patches of the same smooth surface around the corner (same node and material, normals
// within a crease angle), never across creases or material edges.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "animation/radiosity_animation.h"

namespace mflm {

class VertexRadiosity {
public:
    explicit VertexRadiosity(const RadiosityAnimation& r, float crease_degrees = 30.0f);
    // Fills out[4 * p + c] with corner c of patch p at frame index f.
    void evaluate(const RadiosityAnimation& r, int f, std::vector<glm::vec3>& out) const;
    // Whether corners a and b (4 * patch + c) average the same patches with the same weights, so
    // hold the same value at every frame; and a hash that is equal when they do.
    bool same_average(std::size_t a, std::size_t b) const;
    std::uint64_t average_hash(std::size_t corner) const;

private:
    // corner (4 * patch + c) averages patches neighbours[offsets[i] .. offsets[i + 1])
    std::vector<std::uint32_t> offsets_, neighbours_;
    std::vector<float> weights_;  // area of each neighbour, normalised per corner
};

}  // namespace mflm
