// camera.h — the camera of a rendered frame: a glTF camera of the .radani at that frame, or an
// automatic view framing the scene when it has none.
#pragma once
#include <string>

#include <glm/glm.hpp>

#include "animation/radiosity_animation.h"

namespace mflm {

struct FrameCamera {
    glm::mat4 view{1.0f};    // world -> camera (camera looks down -Z, +Y up)
    glm::vec3 eye{0.0f};     // camera position in world space
    float yfov = 0.8f;       // radians
    float znear = 0.01f;
    bool orthographic = false;
    float ymag = 1.0f;       // orthographic: half the view's height in scene units
    glm::vec3 back{0.0f, 0.0f, 1.0f};  // world direction from the scene toward the camera (+Z)

    // whether a surface at `at` with normal `n` shows its front to this camera
    bool sees_front(glm::vec3 n, glm::vec3 at) const {
        return glm::dot(n, orthographic ? back : eye - at) > 0.0f;
    }
};

// Index of the camera whose node or camera is named `name` ("" = the first camera, in node
// order); -1 when the scene has none and no
// name was asked for. Throws InputError for an unknown name, listing the known ones.
int find_camera(const RadiosityAnimation& r, const std::string& name);

// The camera at frame index f (0 = the first frame of the file). camera < 0: the automatic view,
// the same at every frame: from the centre of an enclosed scene (a room), looking along its longer
// horizontal side; otherwise from the front-right-above, framing the box of every frame.
FrameCamera frame_camera(const RadiosityAnimation& r, int camera, int f);
// The automatic view alone (frame_camera's camera < 0): it looks over every patch at every frame,
// so a caller drawing many frames makes it once.
FrameCamera automatic_camera(const RadiosityAnimation& r);

}  // namespace mflm
