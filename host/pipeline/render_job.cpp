// render_job.cpp — frames rendered in parallel, each by its own rasterizer: patches placed at
// their frame, back faces culled, Gouraud-shaded vertex radiance B/pi, one exposure for all;
// written as numbered images, or encoded in order into one movie.
#include "pipeline/render_job.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "io/image_io.h"
#include "io/movie_file.h"
#include "render/camera.h"
#include "render/rasterizer.h"
#include "render/tone_map.h"
#include "render/vertex_radiosity.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/parallel.h"
#include "util/progress.h"

namespace mflm {
namespace {

namespace fs = std::filesystem;

// The frames of one render: what every frame shares.
struct FrameSetup {
    const RadiosityAnimation& r;
    const VertexRadiosity vertex;
    int camera, width, height, supersampling;
    std::optional<FrameCamera> automatic;  // the automatic view, made once (camera < 0)
    explicit FrameSetup(const RadiosityAnimation& a, int cam, int w, int h, int ss)
        : r(a), vertex(a), camera(cam), width(w), height(h), supersampling(ss) {
        if (camera < 0) automatic = automatic_camera(a);
    }
};

// What one thread draws with.
struct FrameCanvas {
    Rasterizer rast;
    std::vector<glm::vec3> vrad;
    explicit FrameCanvas(const FrameSetup& s) : rast(s.width, s.height, std::max(1, s.supersampling)) {}
};

// Frame index f drawn into `image` (linear radiance rgb, top row first).
void draw_frame(const FrameSetup& s, FrameCanvas& canvas, int f, std::vector<float>& image) {
    const RadiosityAnimation& r = s.r;
    Rasterizer& rast = canvas.rast;
    const FrameCamera cam = s.automatic ? *s.automatic : frame_camera(r, s.camera, f);
    if (cam.orthographic) rast.begin_orthographic(cam.view, cam.ymag, cam.znear);
    else rast.begin(cam.view, cam.yfov, cam.znear);
    s.vertex.evaluate(r, f, canvas.vrad);
    for (std::size_t p = 0; p < r.patches.size(); ++p) {
        const AnimationPatch& pp = r.patches[p];
        glm::vec3 w[4];
        for (std::uint32_t c = 0; c < pp.n_corners; ++c) w[c] = r.world_corner(p, f, c);
        glm::vec3 n = glm::cross(w[1] - w[0], w[2] - w[0]);
        if (pp.n_corners == 4) n += glm::cross(w[2] - w[0], w[3] - w[0]);
        if (!cam.sees_front(n, w[0])) continue;  // seen from behind
        glm::vec3 col[4];
        for (std::uint32_t c = 0; c < pp.n_corners; ++c)
            col[c] = canvas.vrad[4 * p + c] * (1.0f / 3.14159265f);  // radiance B / pi
        const glm::vec3 t0p[3] = {w[0], w[1], w[2]}, t0c[3] = {col[0], col[1], col[2]};
        rast.triangle(t0p, t0c);
        if (pp.n_corners == 4) {
            const glm::vec3 t1p[3] = {w[0], w[2], w[3]}, t1c[3] = {col[0], col[2], col[3]};
            rast.triangle(t1p, t1c);
        }
    }
    rast.resolve(image);
}

// Frames [first, first + n) as numbered images, drawn on `threads` threads in any order.
void write_images(const FrameSetup& s, const RenderJob& job, int first, int n, int threads, float exposure) {
    const RadiosityAnimation& r = s.r;
    Progress progress("render");
    run_items_on_threads(
        n, threads,
        [&](int) {
            return [&, canvas = FrameCanvas(s), image = std::vector<float>(),
                    png = std::vector<std::uint8_t>()](int i) mutable {
                draw_frame(s, canvas, first + i - r.first_frame, image);
                char name[32];
                std::snprintf(name, sizeof name, "frame_%04d.%s", first + i, job.format.c_str());
                const std::string path = (fs::path(job.output_dir) / name).string();
                if (job.format == "exr") {
                    write_exr(path, s.width, s.height, image);
                } else {
                    tone_map_srgb8(image, exposure, png);
                    write_png(path, s.width, s.height, png);
                }
            };
        },
        [&](int done) {
            if (!job.quiet) progress.update(double(done) / double(n));
        });
    if (!job.quiet) progress.finish();
}

// Frames [first, first + n) as DIR/animation.mp4: drawn on `threads` threads at most a window of
// frames ahead of the encoder, encoded in order on this one; the file appears once finished (an
// interrupt or an error leaves no file under its name).
void write_movie(const FrameSetup& s, const RenderJob& job, int first, int n, int threads, float exposure) {
    const RadiosityAnimation& r = s.r;
    const double fps = job.fps.value_or(r.fps);
    const std::string path = (fs::path(job.output_dir) / "animation.mp4").string();
    if ((s.width | s.height) & 1 && !job.quiet)
        std::fprintf(stderr, "note: H.264 in yuv420p needs an even size: %dx%d is padded to %dx%d "
                             "(the last column or row repeated)\n",
                     s.width, s.height, s.width + (s.width & 1), s.height + (s.height & 1));
    InterruptGuard interrupts;  // Ctrl-C ends the encode cleanly: no half movie left behind
    std::mutex m;
    std::condition_variable changed;
    std::map<int, std::vector<std::uint8_t>> drawn;
    int encoded = 0;
    bool stop = false;
    const int window = 2 * threads;
    std::atomic<int> next{0};
    auto halt = [&] {
        std::lock_guard<std::mutex> lock(m);
        stop = true;
        changed.notify_all();
    };
    // a wait that also ends on Ctrl-C (polled: a signal handler cannot notify)
    auto wait_until = [&](std::unique_lock<std::mutex>& lock, auto ready) {
        while (!changed.wait_for(lock, std::chrono::milliseconds(100), ready))
            if (interrupt_requested()) return false;
        return true;
    };
    auto encode_in_order = [&](const std::string& tmp) {
        MovieFile movie(tmp, path, s.width, s.height, fps, job.quality);
        Progress progress("render");
        for (int i = 0; i < n; ++i) {
            std::vector<std::uint8_t> rgb;
            {
                std::unique_lock<std::mutex> lock(m);
                const bool ready = wait_until(lock, [&] { return stop || drawn.count(i) > 0; });
                if (ready && drawn.count(i) == 0) return;  // a drawing thread failed: its error is rethrown
                if (ready) {
                    rgb = std::move(drawn[i]);
                    drawn.erase(i);
                    encoded = i + 1;
                    changed.notify_all();
                }
            }
            if (interrupt_requested()) {
                progress.stop();
                throw Interrupted("render interrupted (signal " + std::to_string(interrupt_signal()) +
                                  "): no movie written");
            }
            movie.add(rgb);
            if (!job.quiet) progress.update(double(i + 1) / double(n));
        }
        movie.finish();
        if (!job.quiet) progress.finish();
    };
    auto draw_ahead = [&] {
        FrameCanvas canvas(s);
        std::vector<float> image;
        for (int i = next++; i < n; i = next++) {
            {
                std::unique_lock<std::mutex> lock(m);
                if (!wait_until(lock, [&] { return stop || i < encoded + window; }) || stop) return;
            }
            draw_frame(s, canvas, first + i - r.first_frame, image);
            std::vector<std::uint8_t> rgb;
            tone_map_srgb8(image, exposure, rgb);
            std::lock_guard<std::mutex> lock(m);
            drawn[i] = std::move(rgb);
            changed.notify_all();
        }
    };
    write_atomically(path, "the movie", [&](const std::string& tmp, std::string*) {
        remove_on_forced_exit(tmp);  // a second Ctrl-C ends at once: without the half movie
        struct Forget { ~Forget() { remove_on_forced_exit(""); } } forget;
        run_on_threads(
            threads + 1,
            [&](int t) {
                try {
                    if (t == 0) encode_in_order(tmp);
                    else draw_ahead();
                } catch (...) {
                    halt();  // the others stop waiting
                    throw;
                }
                if (t == 0) halt();  // every frame encoded (or none left to wait for)
            },
            halt);  // a drawing thread that cannot start: the started ones stop waiting
        return true;
    });
}

}  // namespace

std::pair<int, int> frames_asked(const RadiosityAnimation& r, std::optional<int> first_frame,
                                 std::optional<int> last_frame) {
    const int first = first_frame.value_or(r.first_frame);
    const int last = last_frame.value_or(r.last_frame);
    if (first < r.first_frame || last > r.last_frame || last < first)
        throw UsageError("--frames " + std::to_string(first) + "-" + std::to_string(last) +
                         ": the file holds frames " + std::to_string(r.first_frame) + "-" +
                         std::to_string(r.last_frame));
    return {first, last};
}

void create_output_dir(const std::string& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir)) throw EnvironmentError("-o " + dir + ": cannot create the output directory");
}

RenderResult run_render_job(const RadiosityAnimation& r, const RenderJob& job) {
    auto t0 = std::chrono::steady_clock::now();
    MFLM_CHECK(job.format == "png" || job.format == "exr" || job.format == "mp4", job.format);
    const auto [first, last] = frames_asked(r, job.first_frame, job.last_frame);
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
    create_output_dir(job.output_dir);

    RenderResult res;
    res.camera = camera >= 0 ? r.cameras[std::size_t(camera)].name : "auto";
    // one exposure for the file's whole sequence, whichever frames are rendered: frames rendered
    // apart (render --frames on a farm) are the frames of one render
    res.exposure = job.exposure.value_or(auto_exposure(r, 0, r.frame_count() - 1));
    const FrameSetup setup(r, camera, width, height, job.supersampling);
    const int n_frames = last - first + 1;
    const int threads = threads_for(job.threads, n_frames);
    if (job.format == "mp4") write_movie(setup, job, first, n_frames, threads, res.exposure);
    else write_images(setup, job, first, n_frames, threads, res.exposure);
    res.frames = n_frames;
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace mflm
