// camera.cpp — camera matrices per frame, and the automatic framing.
#include "render/camera.h"

#include <cfloat>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "util/error.h"

namespace mflm {

int find_camera(const Radani& r, const std::string& name) {
    if (name.empty()) return r.cameras.empty() ? -1 : 0;
    std::string known;
    for (std::size_t i = 0; i < r.cameras.size(); ++i) {
        if (r.cameras[i].name == name || r.cameras[i].camera_name == name) return static_cast<int>(i);
        known += (known.empty() ? "" : ", ") + r.cameras[i].name;
    }
    throw UsageError("--camera '" + name + "': the scene has no such camera" +
                     (known.empty() ? std::string(" (it has none)") : " (it has: " + known + ")"));
}

FrameCamera frame_camera(const Radani& r, int camera, int f) {
    FrameCamera fc;
    if (camera >= 0) {
        const RadaniCamera& c = r.cameras[std::size_t(camera)];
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
        return fc;
    }
    // the box of every patch at every frame
    glm::vec3 lo(FLT_MAX), hi(-FLT_MAX);
    const int k = r.frame_count();
    for (const auto& p : r.patches) {
        for (std::uint32_t c = 0; c < p.n_corners; ++c) {
            if (p.group < 0) {
                lo = glm::min(lo, p.corners[c]);
                hi = glm::max(hi, p.corners[c]);
                continue;
            }
            const auto& fw = r.group_forward[std::size_t(p.group)];
            for (int g = 0; g < k; ++g) {
                const float* m = &fw[std::size_t(g) * 12];
                glm::vec3 q;
                for (int row = 0; row < 3; ++row)
                    q[row] = m[4 * row] * p.corners[c].x + m[4 * row + 1] * p.corners[c].y +
                             m[4 * row + 2] * p.corners[c].z + m[4 * row + 3];
                lo = glm::min(lo, q);
                hi = glm::max(hi, q);
            }
        }
    }
    glm::vec3 centre = 0.5f * (lo + hi);
    float radius = 0.5f * glm::length(hi - lo);
    if (!(radius > 0.0f)) radius = 1.0f;
    fc.yfov = 0.8f;
    glm::vec3 dir = glm::normalize(glm::vec3(0.6f, 0.45f, 1.0f));  // glTF is +Y up
    float dist = radius / std::sin(0.5f * fc.yfov) * 1.05f;
    fc.eye = centre + dir * dist;
    fc.view = glm::lookAt(fc.eye, centre, glm::vec3(0.0f, 1.0f, 0.0f));
    fc.znear = std::max(1e-4f * dist, dist - radius * 1.5f > 0.0f ? 0.5f * (dist - radius) : 1e-3f * dist);
    return fc;
}

}  // namespace mflm
