// export_job.h — a .radani animation baked into glTF files other tools open (what `mflm export`
// does): DIR/frame_NNNN.glb per frame, the vertex radiance B/pi (times an exposure, clamped to
// [0, 1] as glTF requires) as COLOR_0 under unlit materials, the unclamped radiance as _RADIANCE,
// the frame's node matrices and the cameras.
#pragma once
#include <optional>
#include <string>

#include "animation/radiosity_animation.h"

namespace mflm {

struct ExportJob {
    std::string output_dir;
    std::optional<int> first_frame, last_frame;  // frame numbers; default all in the file
    float exposure = 1.0f;                       // multiplier on the linear radiance written
    int threads = 0;                             // 0 = all cores
    bool quiet = false;
};

struct ExportResult {
    int frames = 0;
    std::size_t vertices = 0, triangles = 0;  // of a frame
    std::size_t bytes = 0;                    // of every file written
    double clipped = 0.0;                     // the fraction of vertex colours over 1, clamped
    double seconds = 0.0;
};

ExportResult run_export_job(const RadiosityAnimation& r, const ExportJob& job);

}  // namespace mflm
