// rasterizer.cpp — edge functions evaluated from a canonical endpoint order, so the two triangles
// sharing an edge compute exactly opposite values there and the tie rule splits it exactly.
#include "render/rasterizer.h"

#include <algorithm>
#include <cmath>

namespace mflm {
namespace {

struct S {  // a screen-space vertex
    float x, y;
    float inv_z;       // 1 / depth (perspective-correct weights)
    glm::vec3 col_z;   // colour / depth
};

// Edge function of the edge a -> b at point p, computed from the lexicographically smaller
// endpoint, so edge b -> a gives exactly the negated value.
inline float edge(const S& a, const S& b, float px, float py) {
    const bool swap = (b.x < a.x) || (b.x == a.x && b.y < a.y);
    const S& u = swap ? b : a;
    const S& v = swap ? a : b;
    float e = (v.x - u.x) * (py - u.y) - (v.y - u.y) * (px - u.x);
    return swap ? -e : e;
}

// Tie rule: a sample exactly on an edge belongs to one of the two triangles sharing it; the
// directions are opposite, so exactly one of them owns it.
inline bool owns(const S& a, const S& b) {
    float dx = b.x - a.x, dy = b.y - a.y;
    return dy > 0.0f || (dy == 0.0f && dx < 0.0f);
}

}  // namespace

Rasterizer::Rasterizer(int width, int height, int ss)
    : w_(width), h_(height), ss_(ss), sw_(width * ss), sh_(height * ss),
      depth_(std::size_t(sw_) * std::size_t(sh_), 0.0f),
      colour_(std::size_t(sw_) * std::size_t(sh_), glm::vec3(0.0f)) {}

void Rasterizer::begin_orthographic(const glm::mat4& view, float ymag, float znear) {
    begin(view, 1.0f, znear);
    orthographic_ = true;
    ymag_ = ymag;
}

void Rasterizer::begin(const glm::mat4& view, float yfov, float znear) {
    view_ = view;
    orthographic_ = false;
    f_ = 1.0f / std::tan(0.5f * yfov);
    aspect_ = float(w_) / float(h_);
    znear_ = znear;
    std::fill(depth_.begin(), depth_.end(), 0.0f);
    std::fill(colour_.begin(), colour_.end(), glm::vec3(0.0f));
    writes_ = 0;
}

void Rasterizer::triangle(const glm::vec3 p[3], const glm::vec3 c[3]) {
    Vtx in[3];
    for (int k = 0; k < 3; ++k) in[k] = {glm::vec3(view_ * glm::vec4(p[k], 1.0f)), c[k]};
    // clip against the near plane z = -znear (in front: z < -znear)
    Vtx poly[4];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
        const Vtx& a = in[k];
        const Vtx& b = in[(k + 1) % 3];
        const bool ia = a.view.z <= -znear_, ib = b.view.z <= -znear_;
        if (ia) poly[n++] = a;
        if (ia != ib) {
            float t = (-znear_ - a.view.z) / (b.view.z - a.view.z);
            poly[n++] = {a.view + t * (b.view - a.view), a.col + t * (b.col - a.col)};
        }
    }
    if (n < 3) return;
    Vtx t0[3] = {poly[0], poly[1], poly[2]};
    raster(t0);
    if (n == 4) {
        Vtx t1[3] = {poly[0], poly[2], poly[3]};
        raster(t1);
    }
}

void Rasterizer::raster(const Vtx v[3]) {
    S s[3];
    for (int k = 0; k < 3; ++k) {
        const float depth = -v[k].view.z;
        // orthographic: the screen is an affine image of the view, so depth and colour
        // interpolate linearly (inv_z then holds the depth itself, col_z the colour)
        const float ndc_x = orthographic_ ? v[k].view.x / (ymag_ * aspect_)
                                          : f_ / aspect_ * v[k].view.x / depth;
        const float ndc_y = orthographic_ ? v[k].view.y / ymag_ : f_ * v[k].view.y / depth;
        s[k].x = (ndc_x + 1.0f) * 0.5f * float(sw_);
        s[k].y = (1.0f - ndc_y) * 0.5f * float(sh_);
        s[k].inv_z = orthographic_ ? depth : 1.0f / depth;
        s[k].col_z = orthographic_ ? v[k].col : v[k].col * s[k].inv_z;
    }
    float area = edge(s[0], s[1], s[2].x, s[2].y);
    if (area == 0.0f) return;
    if (area < 0.0f) {
        std::swap(s[1], s[2]);
        area = -area;
    }
    const float inv_area = 1.0f / area;
    const int x0 = std::max(0, int(std::floor(std::min({s[0].x, s[1].x, s[2].x}))));
    const int x1 = std::min(sw_ - 1, int(std::ceil(std::max({s[0].x, s[1].x, s[2].x}))));
    const int y0 = std::max(0, int(std::floor(std::min({s[0].y, s[1].y, s[2].y}))));
    const int y1 = std::min(sh_ - 1, int(std::ceil(std::max({s[0].y, s[1].y, s[2].y}))));
    const bool own0 = owns(s[1], s[2]), own1 = owns(s[2], s[0]), own2 = owns(s[0], s[1]);
    for (int y = y0; y <= y1; ++y) {
        const float py = float(y) + 0.5f;
        for (int x = x0; x <= x1; ++x) {
            const float px = float(x) + 0.5f;
            const float w0 = edge(s[1], s[2], px, py);
            const float w1 = edge(s[2], s[0], px, py);
            const float w2 = edge(s[0], s[1], px, py);
            if (w0 < 0.0f || w1 < 0.0f || w2 < 0.0f) continue;
            if ((w0 == 0.0f && !own0) || (w1 == 0.0f && !own1) || (w2 == 0.0f && !own2)) continue;
            const float b0 = w0 * inv_area, b1 = w1 * inv_area, b2 = w2 * inv_area;
            const float w = b0 * s[0].inv_z + b1 * s[1].inv_z + b2 * s[2].inv_z;
            const float inv_z = orthographic_ ? 1.0f / w : w;
            const std::size_t i = std::size_t(y) * std::size_t(sw_) + std::size_t(x);
            ++writes_;
            if (inv_z <= depth_[i]) continue;
            depth_[i] = inv_z;
            const glm::vec3 c = b0 * s[0].col_z + b1 * s[1].col_z + b2 * s[2].col_z;
            colour_[i] = orthographic_ ? c : c / inv_z;
        }
    }
}

void Rasterizer::resolve(std::vector<float>& rgb) const {
    rgb.assign(std::size_t(w_) * std::size_t(h_) * 3, 0.0f);
    const float norm = 1.0f / float(ss_ * ss_);
    for (int y = 0; y < h_; ++y)
        for (int x = 0; x < w_; ++x) {
            glm::vec3 s(0.0f);
            for (int j = 0; j < ss_; ++j)
                for (int i = 0; i < ss_; ++i)
                    s += colour_[std::size_t(y * ss_ + j) * std::size_t(sw_) + std::size_t(x * ss_ + i)];
            s *= norm;
            float* o = &rgb[(std::size_t(y) * std::size_t(w_) + std::size_t(x)) * 3];
            o[0] = s.x;
            o[1] = s.y;
            o[2] = s.z;
        }
}

std::size_t Rasterizer::covered_samples() const {
    return std::size_t(std::count_if(depth_.begin(), depth_.end(), [](float d) { return d > 0.0f; }));
}

}  // namespace mflm
