// rasterizer.h — a z-buffer rasterizer with supersampling: triangles with per-vertex colour,
// clipped at the near plane, perspective-correct interpolation, a shared-edge rule that covers
// every sample exactly once.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace mflm {

class Rasterizer {
public:
    // An image of width x height pixels, each sampled on an ss x ss grid.
    Rasterizer(int width, int height, int ss);

    // Clears to black at infinite depth; sets the projection (vertical field of view in radians,
    // aspect = width / height, near plane distance).
    void begin(const glm::mat4& view, float yfov, float znear);
    // The same with an orthographic projection: ymag is half the view's height in scene units
    // (the width follows the image's aspect); colours interpolate linearly on the screen.
    void begin_orthographic(const glm::mat4& view, float ymag, float znear);

    // Draws a triangle given in world space with a colour per vertex. Both windings are drawn
    // (cull before calling).
    void triangle(const glm::vec3 p[3], const glm::vec3 c[3]);

    // The average of each pixel's samples, row-major from the top-left, rgb.
    void resolve(std::vector<float>& rgb) const;

    // samples covered by some triangle (for tests)
    std::size_t covered_samples() const;
    // how many triangles wrote each sample at least once, summed (a test of the edge rule: with no
    // overlap in depth this equals covered_samples())
    std::uint64_t sample_writes() const { return writes_; }

    int width() const { return w_; }
    int height() const { return h_; }

private:
    struct Vtx {
        glm::vec3 view;  // camera space position
        glm::vec3 col;
    };
    void raster(const Vtx v[3]);

    int w_, h_, ss_, sw_, sh_;
    glm::mat4 view_{1.0f};
    float f_ = 1.0f, aspect_ = 1.0f, znear_ = 0.01f;
    bool orthographic_ = false;
    float ymag_ = 1.0f;
    std::vector<float> depth_;   // 1 / z_view of the nearest sample (0 = empty)
    std::vector<glm::vec3> colour_;
    std::uint64_t writes_ = 0;
};

}  // namespace mflm
