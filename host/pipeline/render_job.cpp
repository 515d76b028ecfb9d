// render_job.cpp — frames rendered in parallel, each by its own rasterizer: patches placed at
// their frame, back faces culled, Gouraud-shaded vertex radiance B/pi, one exposure for all.
#include "pipeline/render_job.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>

#include "io/image_io.h"
#include "render/camera.h"
#include "render/rasterizer.h"
#include "render/tone_map.h"
#include "render/vertex_radiosity.h"
#include "util/error.h"
#include "util/progress.h"

namespace mflm {

RenderResult run_render_job(const RadiosityAnimation& r, const RenderJob& job) {
    auto t0 = std::chrono::steady_clock::now();
    MFLM_CHECK(job.format == "png" || job.format == "exr", job.format);
    const int first = job.first_frame.value_or(r.first_frame);
    const int last = job.last_frame.value_or(r.last_frame);
    if (first < r.first_frame || last > r.last_frame || last < first)
        throw UsageError("--frames " + std::to_string(first) + "-" + std::to_string(last) +
                         ": the file holds frames " + std::to_string(r.first_frame) + "-" +
                         std::to_string(r.last_frame));
    const int camera = find_camera(r, job.camera);
    int width = job.width, height = job.height;
    if (width <= 0 || height <= 0) {
        const AnimationCamera* c = camera >= 0 ? &r.cameras[std::size_t(camera)] : nullptr;
        const float aspect = c && c->orthographic ? c->xmag / c->ymag
                             : c && c->aspect > 0.0f ? c->aspect
                                                     : 4.0f / 3.0f;
        width = 640;
        height = std::max(1, int(std::lround(640.0f / aspect)));
    }
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(job.output_dir, ec);
    if (!fs::is_directory(job.output_dir))
        throw EnvironmentError("-o " + job.output_dir + ": cannot create the output directory");

    RenderResult res;
    res.camera = camera >= 0 ? r.cameras[std::size_t(camera)].name : "auto";
    // one exposure for the file's whole sequence, whichever frames are rendered: frames rendered
    // apart (render --frames on a farm) are the frames of one render
    res.exposure = job.exposure.value_or(auto_exposure(r, 0, r.frame_count() - 1));
    const VertexRadiosity vertex(r);
    const int n_frames = last - first + 1;
    int threads = job.threads > 0 ? job.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::min(threads, n_frames);

    Progress progress("render");
    std::atomic<int> next{0}, done{0};
    std::mutex error_mutex;
    std::exception_ptr error;
    auto worker = [&]() {
        try {
            Rasterizer rast(width, height, std::max(1, job.supersampling));
            std::vector<glm::vec3> vrad;
            std::vector<float> image;
            std::vector<std::uint8_t> png;
            for (int i = next++; i < n_frames; i = next++) {
                const int f = first + i - r.first_frame;  // index into the file
                const FrameCamera cam = frame_camera(r, camera, f);
                if (cam.orthographic) rast.begin_orthographic(cam.view, cam.ymag, cam.znear);
                else rast.begin(cam.view, cam.yfov, cam.znear);
                vertex.evaluate(r, f, vrad);
                for (std::size_t p = 0; p < r.patches.size(); ++p) {
                    const AnimationPatch& pp = r.patches[p];
                    glm::vec3 w[4];
                    for (std::uint32_t c = 0; c < pp.n_corners; ++c) w[c] = r.world_corner(p, f, c);
                    glm::vec3 n = glm::cross(w[1] - w[0], w[2] - w[0]);
                    if (pp.n_corners == 4) n += glm::cross(w[2] - w[0], w[3] - w[0]);
                    if (!cam.sees_front(n, w[0])) continue;  // seen from behind
                    glm::vec3 col[4];
                    for (std::uint32_t c = 0; c < pp.n_corners; ++c)
                        col[c] = vrad[4 * p + c] * (1.0f / 3.14159265f);  // radiance B / pi
                    const glm::vec3 t0p[3] = {w[0], w[1], w[2]}, t0c[3] = {col[0], col[1], col[2]};
                    rast.triangle(t0p, t0c);
                    if (pp.n_corners == 4) {
                        const glm::vec3 t1p[3] = {w[0], w[2], w[3]}, t1c[3] = {col[0], col[2], col[3]};
                        rast.triangle(t1p, t1c);
                    }
                }
                rast.resolve(image);
                char name[32];
                std::snprintf(name, sizeof name, "frame_%04d.%s", first + i, job.format.c_str());
                const std::string path = (fs::path(job.output_dir) / name).string();
                if (job.format == "exr") {
                    write_exr(path, width, height, image);
                } else {
                    tone_map_srgb8(image, res.exposure, png);
                    write_png(path, width, height, png);
                }
                int d = ++done;
                if (!job.quiet) {
                    std::lock_guard<std::mutex> lock(error_mutex);
                    progress.update(double(d) / double(n_frames));
                }
            }
        } catch (...) {
            std::lock_guard<std::mutex> lock(error_mutex);
            if (!error) error = std::current_exception();
            next = n_frames;
        }
    };
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (error) std::rethrow_exception(error);
    if (!job.quiet) progress.finish();
    res.frames = n_frames;
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace mflm
