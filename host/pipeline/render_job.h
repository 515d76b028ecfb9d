// render_job.h — a .radani animation to an image sequence or a movie (what `mflm render` does).
#pragma once
#include <optional>
#include <string>
#include <utility>

#include "animation/radiosity_animation.h"

namespace mflm {

struct RenderJob {
    std::string output_dir;
    std::string camera;              // "" = the scene's first camera, or the automatic view
    int width = 0, height = 0;       // 0: 640 wide, the height from the camera's aspect (4:3 else)
    int supersampling = 3;           // ss x ss samples per pixel
    std::string format = "png";      // png | exr | mp4 (DIR/animation.mp4, H.264)
    std::optional<float> fps;        // mp4: frames per second; default the file's
    int quality = 18;                // mp4: x264's constant rate factor, 0 (lossless) to 51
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

// What render, export and view share: the file's frames [first, last] a job asks for (default
// every frame), checked against the file (UsageError); the output folder made (EnvironmentError).
std::pair<int, int> frames_asked(const RadiosityAnimation& r, std::optional<int> first, std::optional<int> last);
void create_output_dir(const std::string& dir);

}  // namespace mflm
