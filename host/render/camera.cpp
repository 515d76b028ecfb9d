// camera.cpp — camera matrices per frame, and the automatic view: from inside an enclosed scene,
// else framing the box of every frame from the front-right-above.
#include "render/camera.h"

#include <cfloat>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "util/error.h"

namespace mflm {

int find_camera(const RadiosityAnimation& r, const std::string& name) {
    if (name.empty()) return r.cameras.empty() ? -1 : 0;
    std::string known;
    for (std::size_t i = 0; i < r.cameras.size(); ++i) {
        if (r.cameras[i].name == name || r.cameras[i].camera_name == name) return static_cast<int>(i);
        known += (known.empty() ? "" : ", ") + r.cameras[i].name;
    }
    throw InputError("camera '" + name + "': the scene has no such camera" +
                     (known.empty() ? std::string(" (it has none)") : " (it has: " + known + ")"));
}

namespace {

// Nearest hit of the ray o + t d (t > 0) with the static patches: its patch, or -1.
int nearest_static_patch(const RadiosityAnimation& r, glm::vec3 o, glm::vec3 d) {
    float best = FLT_MAX;
    int hit = -1;
    for (std::size_t p = 0; p < r.patches.size(); ++p) {
        const AnimationPatch& pp = r.patches[p];
        if (pp.group >= 0) continue;
        for (std::uint32_t k = 1; k + 1 < pp.n_corners; ++k) {
            const glm::vec3 a = pp.corners[0], e1 = pp.corners[k] - a, e2 = pp.corners[k + 1] - a;
            const glm::vec3 q = glm::cross(d, e2);
            const float det = glm::dot(e1, q);
            if (std::fabs(det) < 1e-20f) continue;
            const glm::vec3 s = o - a;
            const float u = glm::dot(s, q) / det;
            const glm::vec3 rr = glm::cross(s, e1);
            const float v = glm::dot(d, rr) / det;
            const float t = glm::dot(e2, rr) / det;
            if (u < 0.0f || v < 0.0f || u + v > 1.0f || !(t > 0.0f) || t >= best) continue;
            best = t;
            hit = static_cast<int>(p);
        }
    }
    return hit;
}

}  // namespace

FrameCamera frame_camera(const RadiosityAnimation& r, int camera, int f) {
    FrameCamera fc;
    if (camera >= 0) {
        const AnimationCamera& c = r.cameras[std::size_t(camera)];
        glm::mat4 w(1.0f);
        for (int row = 0; row < 3; ++row)
            for (int col = 0; col < 4; ++col) w[col][row] = c.world[std::size_t(f) * 12 + std::size_t(row * 4 + col)];
        // glTF cameras are not scaled; drop any scale an exporter left on the node
        for (int a = 0; a < 3; ++a) {
            float l = glm::length(glm::vec3(w[a]));
            if (l > 0.0f) w[a] /= l;
        }
        fc.view = glm::inverse(w);
        fc.eye = glm::vec3(w[3]);
        fc.yfov = c.yfov > 0.0f ? c.yfov : 0.8f;
        fc.znear = c.znear > 0.0f ? c.znear : 0.01f;
        fc.back = glm::vec3(w[2]);
        if (c.orthographic) {
            fc.orthographic = true;
            fc.ymag = c.ymag;
            fc.znear = c.znear;  // may be 0: the camera's plane
        }
        return fc;
    }
    return automatic_camera(r);
}

FrameCamera automatic_camera(const RadiosityAnimation& r) {
    FrameCamera fc;
    // the box of every patch at every frame
    glm::vec3 lo(FLT_MAX), hi(-FLT_MAX);
    const int k = r.frame_count();
    for (std::size_t p = 0; p < r.patches.size(); ++p) {
        for (std::uint32_t c = 0; c < r.patches[p].n_corners; ++c) {
            for (int g = 0; g < (r.patches[p].group < 0 ? 1 : k); ++g) {
                const glm::vec3 q = r.world_corner(p, g, c);
                lo = glm::min(lo, q);
                hi = glm::max(hi, q);
            }
        }
    }
    glm::vec3 centre = 0.5f * (lo + hi);
    float radius = 0.5f * glm::length(hi - lo);
    if (!(radius > 0.0f)) radius = 1.0f;
    // an enclosed scene (a room: every axis ray from the centre meets a surface facing it) is
    // seen from inside, looking horizontally along its longer side
    bool enclosed = true;
    const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const auto& d : axes) {
        const int p = nearest_static_patch(r, centre, d);
        if (p < 0 || glm::dot(r.patches[std::size_t(p)].normal, d) >= 0.0f) {
            enclosed = false;
            break;
        }
    }
    if (enclosed) {
        const glm::vec3 ext = hi - lo;
        const glm::vec3 look = ext.x > ext.z ? glm::vec3(-1, 0, 0) : glm::vec3(0, 0, -1);
        fc.yfov = 1.2f;
        fc.eye = centre;
        fc.view = glm::lookAt(centre, centre + look, glm::vec3(0.0f, 1.0f, 0.0f));
        fc.znear = 1e-3f * radius;
        return fc;
    }
    fc.yfov = 0.8f;
    glm::vec3 dir = glm::normalize(glm::vec3(0.6f, 0.45f, 1.0f));  // glTF is +Y up
    float dist = radius / std::sin(0.5f * fc.yfov) * 1.05f;
    fc.eye = centre + dir * dist;
    fc.view = glm::lookAt(fc.eye, centre, glm::vec3(0.0f, 1.0f, 0.0f));
    fc.znear = std::max(1e-4f * dist, dist - radius * 1.5f > 0.0f ? 0.5f * (dist - radius) : 1e-3f * dist);
    return fc;
}

}  // namespace mflm
