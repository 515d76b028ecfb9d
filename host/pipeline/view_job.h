// view_job.h — a .radani animation as a page to walk through in a browser (what `mflm view`
// does): DIR/index.html, the geometry once as scene.glb, every frame's vertex colours (and the
// moving nodes' matrices, the deforming meshes' positions, the camera) in frames.json and
// frame files (a run of frames each), and three.js; served by any static file server. docs/view.md describes the files.
#pragma once
#include <optional>
#include <string>

#include "animation/radiosity_animation.h"

namespace mflm {

struct ViewJob {
    std::string output_dir;
    std::optional<int> first_frame, last_frame;  // frame numbers; default all in the file
    std::optional<float> exposure;               // default: the automatic exposure render uses
    std::string camera;                          // the glTF camera the page follows (empty: the first)
};

struct ViewResult {
    int frames = 0;
    std::size_t vertices = 0, triangles = 0;
    std::size_t bytes = 0;  // of scene.glb, frames.json and the frame files
    float exposure = 1.0f;
    double seconds = 0.0;
};

ViewResult run_view_job(const RadiosityAnimation& r, const ViewJob& job);

}  // namespace mflm
