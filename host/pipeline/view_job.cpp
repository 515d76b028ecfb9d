// view_job.cpp — the page's data: colours tone-mapped as render's PNGs are (one exposure, the
// filmic curve, sRGB) per vertex, 3 bytes a vertex and frame; the moving meshes' matrices and the
// deforming ones' positions as little-endian floats; the camera's matrices as JSON; the embedded
// page and three.js copied beside them.
#include "pipeline/view_job.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <regex>
#include <set>

#include <unistd.h>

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

// The frame data in files of a run of frames each (chunk_name): the page fetches the ones
// it shows, a few at a time, so an animation larger than a browser's buffer still plays. A file
// holds at most kChunkFrames frames and about kChunkBytes; one frame's block must fit a buffer.
constexpr std::size_t kChunkFrames = 64;
constexpr std::uint64_t kChunkBytes = 256ull << 20;
constexpr std::uint64_t kBrowserLimit = 2ull << 30;  // an ArrayBuffer a browser reliably gives

// A view's frame files are named by a tag of their own (frames_TTTTTTTT_NNNN.bin), so a new
// view's files stand beside the last one's until frames.json, renamed into place last, names them.
std::string view_tag() {
    const auto now = std::uint64_t(std::chrono::system_clock::now().time_since_epoch().count());
    const std::uint64_t mixed = (now ^ (std::uint64_t(::getpid()) << 40)) * 0x9e3779b97f4a7c15ull;
    char tag[9];
    std::snprintf(tag, sizeof tag, "%08x", unsigned(mixed >> 32));
    return tag;
}

std::string chunk_name(const std::string& tag, std::size_t c) {
    std::string digits = std::to_string(c);
    if (digits.size() < 4) digits.insert(0, 4 - digits.size(), '0');
    return "frames_" + tag + "_" + digits + ".bin";
}

// Removes the frame data of earlier views from `dir`: their frame files (and the temporaries of
// a view that was killed) other than `kept`, and frames.bin (the one-file layout). Only names
// of the view's own pattern are touched.
void remove_other_frame_files(const std::string& dir, const json& kept) {
    static const std::regex own("frames(_[0-9a-f]{8}_[0-9]{4,}(\\.tmp\\.[0-9]+\\.[0-9]+)?)?\\.bin");
    std::set<std::string> keep;
    for (const json& c : kept) keep.insert(c["file"].get<std::string>());
    std::error_code ec;
    std::vector<fs::path> stale;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (std::regex_match(name, own) && !keep.count(name)) stale.push_back(it->path());
    }
    for (const fs::path& p : stale) fs::remove(p, ec);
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
    // a frame's block: its colours (padded to 4 bytes), then each moving mesh's matrix and each
    // deforming mesh's positions
    const std::size_t colour_bytes = padded4(3 * V);
    json meshes = json::array();
    // what a frame's block holds of each mesh by frame: mesh, its matrix's and positions' offsets
    struct FrameParts {
        std::size_t mesh;
        std::optional<std::size_t> matrix, positions;
    };
    std::vector<FrameParts> by_frame;
    std::size_t stride = colour_bytes;
    for (std::size_t m = 0; m < scene.meshes().size(); ++m) {
        const BakedMesh& bm = scene.meshes()[m];
        if (bm.indices.empty()) continue;  // no triangle: not in scene.glb either
        json mj = {{"name", "mflm_mesh_" + std::to_string(m)}, {"index", m}, {"label", bm.name},
                   {"firstVertex", bm.first_vertex}, {"vertexCount", bm.corner.size()},
                   {"matrix", nullptr}, {"positions", nullptr}};
        FrameParts parts{m, std::nullopt, std::nullopt};
        if (bm.deforming || bm.world_positions) {  // its shape by frame, in its node's space
            mj["positions"] = {{"offset", stride}};
            parts.positions = stride;
            stride += 12 * bm.corner.size();
        }
        if (bm.group >= 0 && !bm.world_positions) {  // its node's place by frame
            mj["matrix"] = {{"offset", stride}};
            parts.matrix = stride;
            stride += 16 * sizeof(float);
        }
        if (parts.matrix || parts.positions) by_frame.push_back(parts);
        meshes.push_back(mj);
    }
    if (stride > kBrowserLimit)
        throw InputError("view: one frame of " + std::to_string(V) + " vertices makes " + std::to_string(stride >> 20) +
                         " MiB of frame data, more than a browser loads at once (2 GiB)");
    const std::size_t per_chunk = std::clamp<std::size_t>(std::size_t(kChunkBytes / stride), 1, kChunkFrames);
    const std::string tag = view_tag();
    std::vector<std::unique_ptr<AtomicFile>> chunk_files;  // renamed into place once every frame is made
    json chunks = json::array();
    std::vector<unsigned char> block;
    std::vector<glm::vec3> radiance, display, pos;
    std::vector<float> flat;
    std::vector<std::uint8_t> srgb;
    Progress progress("view");
    for (std::size_t c0 = 0; c0 < std::size_t(n); c0 += per_chunk) {
        const std::size_t cn = std::min(per_chunk, std::size_t(n) - c0);
        block.assign(cn * stride, 0);
        for (std::size_t j = 0; j < cn; ++j) {
            const int k = int(c0 + j);
            if (interrupt_requested())
                throw Interrupted("view interrupted (signal " + std::to_string(interrupt_signal()) + "): no page written");
            scene.radiance(first + k, radiance);
            flat.assign(glm::value_ptr(radiance.front()), glm::value_ptr(radiance.front()) + 3 * V);
            tone_map_srgb8(flat, res.exposure, srgb);
            unsigned char* at = block.data() + j * stride;
            std::memcpy(at, srgb.data(), srgb.size());
            if (k == 0) {  // scene.glb carries the first frame's colours, as display values
                display.resize(V);
                for (std::size_t v = 0; v < V; ++v)
                    display[v] = glm::vec3(srgb[3 * v], srgb[3 * v + 1], srgb[3 * v + 2]) * (1.0f / 255.0f);
            }
            for (const FrameParts& fp : by_frame) {  // (little-endian hosts only: x86, ARM)
                if (fp.matrix) {
                    const std::array<float, 16> m = scene.node_matrix(fp.mesh, first + k);
                    std::memcpy(at + *fp.matrix, m.data(), sizeof m);
                }
                if (!fp.positions) continue;
                scene.positions(fp.mesh, first + k, pos);
                std::memcpy(at + *fp.positions, pos.data(), 12 * pos.size());
            }
            progress.update(double(k + 1) / double(n));
        }
        const std::string name = chunk_name(tag, chunks.size());
        chunk_files.push_back(std::make_unique<AtomicFile>((fs::path(job.output_dir) / name).string(), "the frames' data"));
        std::string why;
        if (!write_bytes(chunk_files.back()->tmp(), block.data(), block.size(), &why)) chunk_files.back()->commit(false, why);
        chunks.push_back({{"file", name}, {"first", c0}, {"count", cn}});
        res.bytes += block.size();
    }
    progress.finish();
    glm::vec3 lo, hi;
    scene.bounds(lo, hi);
    const json frames = {{"format", "mflm-view 2"}, {"scene", r.scene_name}, {"fps", r.fps},
                         {"frameCount", n}, {"firstFrame", span.first}, {"exposure", res.exposure},
                         {"frameStride", stride}, {"chunks", chunks}, {"colors", {{"offset", 0}}},
                         {"meshes", meshes}, {"camera", camera_json(r, camera, first, n)},
                         {"bounds", {{"min", {lo.x, lo.y, lo.z}}, {"max", {hi.x, hi.y, hi.z}}}}};
    const std::vector<unsigned char> glb = baked_frame_glb(r, scene, first, display, BakedFrameNames{true});
    const std::string text = frames.dump(-1, ' ', false, json::error_handler_t::replace);
    // the new frame files beside the last view's, then the geometry, then frames.json naming them
    for (auto& f : chunk_files) f->commit(true, "");
    write_file_atomically((fs::path(job.output_dir) / "scene.glb").string(), glb);
    write_text_atomically((fs::path(job.output_dir) / "frames.json").string(), "the frames' data", text);
    write_page(job.output_dir);
    remove_other_frame_files(job.output_dir, chunks);
    res.frames = n;
    res.vertices = V;
    res.triangles = scene.triangle_count();
    res.bytes += glb.size() + text.size();
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace mflm
