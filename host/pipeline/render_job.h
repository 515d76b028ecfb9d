// render_job.h — a .radani animation to an image sequence (what `mflm render` does).
#pragma once
#include <optional>
#include <string>

#include "animation/radiosity_animation.h"

namespace mflm {

struct RenderJob {
    std::string output_dir;
    std::string camera;              // "" = the scene's first camera, or the automatic view
    int width = 0, height = 0;       // 0: 640 wide, the height from the camera's aspect (4:3 else)
    int supersampling = 3;           // ss x ss samples per pixel
    std::string format = "png";      // png | exr
    std::optional<int> first_frame, last_frame;  // frame numbers; default all in the file
    std::optional<float> exposure;   // linear multiplier on radiance; default: auto, per sequence
    int threads = 0;                 // 0 = all cores
    bool quiet = false;
};

struct RenderResult {
    int frames = 0;
    float exposure = 1.0f;
    std::string camera;  // the camera used ("auto" for the automatic view)
    double seconds = 0.0;
};

RenderResult run_render_job(const RadiosityAnimation& r, const RenderJob& job);

}  // namespace mflm
