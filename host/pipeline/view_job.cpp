// view_job.cpp — the page's data: colours tone-mapped as render's PNGs are (one exposure, the
// filmic curve, sRGB) per vertex, 3 bytes a vertex and frame; matrices as JSON, positions as
// little-endian floats; the embedded page and three.js copied beside them.
#include "pipeline/view_job.h"

#include <chrono>
#include <cstring>
#include <filesystem>
#include <optional>

#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>

#include "io/baked_gltf.h"
#include "pipeline/render_job.h"
#include "pipeline/view_assets.h"
#include "render/baked_scene.h"
#include "render/camera.h"
#include "render/tone_map.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/progress.h"

namespace mflm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::size_t padded4(std::size_t n) { return (n + 3) / 4 * 4; }

// The camera the page follows (find_camera's index, -1: the file has none): its frames, or the
// automatic view render uses.
json camera_json(const RadiosityAnimation& r, int camera, int first, int n) {
    json c = {{"name", camera >= 0 ? r.cameras[std::size_t(camera)].name : "auto"}};
    const AnimationCamera* ac = camera >= 0 ? &r.cameras[std::size_t(camera)] : nullptr;
    const std::optional<FrameCamera> automatic =
        camera < 0 ? std::optional<FrameCamera>(automatic_camera(r)) : std::nullopt;
    auto at = [&](int f) { return automatic ? *automatic : frame_camera(r, camera, f); };
    const FrameCamera f0 = at(first);
    c["orthographic"] = f0.orthographic;
    c["yfov"] = f0.yfov;
    c["aspect"] = ac ? ac->aspect : 0.0f;
    c["xmag"] = ac ? ac->xmag : 0.0f;
    c["ymag"] = ac ? ac->ymag : 0.0f;
    c["znear"] = f0.znear;
    c["zfar"] = ac ? ac->zfar : 0.0f;
    json matrices = json::array();
    for (int k = 0; k < n; ++k) {
        const glm::mat4 to_world = glm::inverse(at(first + k).view);
        const float* m = glm::value_ptr(to_world);
        matrices.push_back(std::vector<float>(m, m + 16));
    }
    c["matrices"] = matrices;
    return c;
}

// The page's files, index.html last: a folder with an index.html is a whole view.
void write_page(const std::string& dir) {
    const EmbeddedFile* index = nullptr;
    for (const EmbeddedFile& f : view_assets()) {
        if (std::string(f.name) == "index.html") {
            index = &f;
            continue;
        }
        const fs::path path = fs::path(dir) / f.name;
        std::error_code ec;
        fs::create_directories(path.parent_path(), ec);
        write_file_atomically(path.string(), std::vector<unsigned char>(f.bytes.begin(), f.bytes.end()));
    }
    MFLM_CHECK(index, "the page's index.html embedded");
    write_file_atomically((fs::path(dir) / "index.html").string(),
                          std::vector<unsigned char>(index->bytes.begin(), index->bytes.end()));
}

}  // namespace

ViewResult run_view_job(const RadiosityAnimation& r, const ViewJob& job) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::pair<int, int> span = frames_asked(r, job.first_frame, job.last_frame);
    const int first = span.first - r.first_frame, n = span.second - span.first + 1;  // frame indices
    const int camera = find_camera(r, job.camera);  // (an unknown name said before any work)
    if (*view_assets_missing()) throw EnvironmentError(std::string("view: ") + view_assets_missing());
    create_output_dir(job.output_dir);
    InterruptGuard interrupts;  // Ctrl-C stops between frames, before the page is written
    ViewResult res;
    res.exposure = job.exposure.value_or(auto_exposure(r, 0, r.frame_count() - 1));
    const BakedScene scene(r);
    const std::size_t V = scene.vertex_count();
    if (V == 0) throw InputError("view: the animation has no patches to show");
    const std::size_t colour_stride = padded4(3 * V);
    json meshes = json::array();
    std::size_t position_bytes = 0;
    for (std::size_t m = 0; m < scene.meshes().size(); ++m) {
        const BakedMesh& bm = scene.meshes()[m];
        if (bm.indices.empty()) continue;  // no triangle: not in scene.glb either
        json mj = {{"name", "mflm_mesh_" + std::to_string(m)}, {"index", m}, {"label", bm.name},
                   {"firstVertex", bm.first_vertex}, {"vertexCount", bm.corner.size()},
                   {"matrices", nullptr}, {"positions", nullptr}};
        if (bm.deforming || bm.world_positions) {  // its shape by frame, in its node's space
            mj["positions"] = {{"offset", colour_stride * std::size_t(n) + position_bytes},
                               {"frameStride", 12 * bm.corner.size()}};
            position_bytes += 12 * bm.corner.size() * std::size_t(n);
        }
        if (bm.group >= 0 && !bm.world_positions) {  // its node's place by frame
            mj["matrices"] = json::array();
            for (int k = 0; k < n; ++k) mj["matrices"].push_back(scene.node_matrix(m, first + k));
        }
        meshes.push_back(mj);
    }
    const std::uint64_t bin_bytes = std::uint64_t(colour_stride) * std::uint64_t(n) + position_bytes;
    constexpr std::uint64_t kBrowserLimit = 2ull << 30;  // an ArrayBuffer a browser reliably gives
    if (bin_bytes > kBrowserLimit)
        throw InputError("view: " + std::to_string(n) + " frames of " + std::to_string(V) + " vertices make " +
                         std::to_string(bin_bytes >> 20) + " MiB of frame data, more than a browser loads at once "
                         "(2 GiB): view fewer frames at a time (--frames A-B)");
    std::vector<unsigned char> bin(bin_bytes, 0);
    std::vector<glm::vec3> radiance, display;
    std::vector<float> flat;
    std::vector<std::uint8_t> srgb;
    Progress progress("view");
    for (int k = 0; k < n; ++k) {
        if (interrupt_requested())
            throw Interrupted("view interrupted (signal " + std::to_string(interrupt_signal()) + "): no page written");
        scene.radiance(first + k, radiance);
        flat.assign(glm::value_ptr(radiance.front()), glm::value_ptr(radiance.front()) + 3 * V);
        tone_map_srgb8(flat, res.exposure, srgb);
        std::memcpy(bin.data() + colour_stride * std::size_t(k), srgb.data(), srgb.size());
        if (k == 0) {  // scene.glb carries the first frame's colours, as display values
            display.resize(V);
            for (std::size_t v = 0; v < V; ++v)
                display[v] = glm::vec3(srgb[3 * v], srgb[3 * v + 1], srgb[3 * v + 2]) * (1.0f / 255.0f);
        }
        for (const json& mj : meshes) {
            if (mj["positions"].is_null()) continue;
            std::vector<glm::vec3> pos;
            scene.positions(mj["index"].get<std::size_t>(), first + k, pos);
            const std::size_t at = mj["positions"]["offset"].get<std::size_t>() + 12 * pos.size() * std::size_t(k);
            std::memcpy(bin.data() + at, pos.data(), 12 * pos.size());  // little-endian hosts only (x86, ARM)
        }
        progress.update(double(k + 1) / double(n));
    }
    progress.finish();
    glm::vec3 lo, hi;
    scene.bounds(lo, hi);
    const json frames = {{"format", "mflm-view 1"}, {"scene", r.scene_name}, {"fps", r.fps},
                         {"frameCount", n}, {"firstFrame", span.first}, {"exposure", res.exposure},
                         {"colors", {{"offset", 0}, {"frameStride", colour_stride}}},
                         {"meshes", meshes}, {"camera", camera_json(r, camera, first, n)},
                         {"bounds", {{"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}}}};
    const std::vector<unsigned char> glb = baked_frame_glb(r, scene, first, display, BakedFrameNames{true});
    const std::string text = frames.dump(-1, ' ', false, json::error_handler_t::replace);
    write_file_atomically((fs::path(job.output_dir) / "scene.glb").string(), glb);
    write_file_atomically((fs::path(job.output_dir) / "frames.bin").string(), bin);
    write_text_atomically((fs::path(job.output_dir) / "frames.json").string(), "the frames' data", text);
    write_page(job.output_dir);
    res.frames = n;
    res.vertices = V;
    res.triangles = scene.triangle_count();
    res.bytes = glb.size() + bin.size() + text.size();
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace mflm
