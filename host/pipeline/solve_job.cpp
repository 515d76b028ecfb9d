// solve_job.cpp — the solve pipeline with its notes and progress on stderr.
#include "pipeline/solve_job.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <optional>
#include <system_error>
#include <utility>
#include <nlohmann/json.hpp>

#include "cl/cl_context.h"
#include "engine/line_batch.h"
#include "engine/line_plan.h"
#include "engine/memory_plan.h"
#include "engine/patch_scene.h"
#include "engine/solve_parts.h"
#include "io/checkpoint.h"
#include "scene/gltf_scene.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/interrupt.h"
#include "util/memory.h"
#include "util/parallel.h"
#include "util/progress.h"
#include "util/version.h"

namespace mflm {

FrameRange select_frames(const Scene& scene, std::optional<int> first, std::optional<int> last,
                         float fps) {
    MFLM_CHECK(fps > 0.0f, "fps " << fps);
    FrameRange r = default_frames(scene, fps);
    if (first) r.first = *first;
    if (last) r.last = *last;
    if (r.first < 0) throw UsageError("--frames: frame numbers start at 0");
    if (r.last < r.first)
        throw UsageError("--frames: the range " + std::to_string(r.first) + "-" +
                         std::to_string(r.last) + " is empty or reversed");
    if (r.count() > kMaxFrames)
        throw UsageError("--frames: " + std::to_string(r.count()) + " frames are over the " +
                         std::to_string(kMaxFrames) + " one solve takes");
    return r;
}

FrameRange whole_animation(const Scene& scene, const FrameRange& frames) {
    FrameRange whole = frames;
    whole.first = 0;
    try {
        whole.last = default_frames(scene, frames.fps).last;
    } catch (const InputError&) {  // an animation too long to solve whole: its frames up to the part's
        whole.last = frames.last;
    }
    return whole;
}

RadiosityAnimation make_radani_scene(const Scene& scene, const PatchScene& ps, const SolveOptions& opt,
                                     const FrameRange& whole) {
    const bool independent = opt.independent;
    const SolvedChains chains = solved_chains(opt);
    RadiosityAnimation r;
    r.has_part = true;
    r.part.options_hash = answer_fingerprint(scene.content_hash, ps.frames.fps, ps.patch_size, ps.patch_count(), opt);
    r.part.options = describe_answer_options(ps.frames.fps, ps.patch_size, ps.patch_count(), opt);
    r.part.whole_first = whole.first;
    r.part.whole_last = whole.last;
    r.part.first_chain = chains.first;
    r.part.chains = chains.solved;
    r.part.chains_total = chains.total;
    r.part.state_hash = ps.states.hash;
    r.scene_name = scene.name;
    r.scene_hash = scene.content_hash;
    r.lines = opt.lines;
    r.seed = opt.seed;
    r.fps = ps.frames.fps;
    r.first_frame = ps.frames.first;
    r.last_frame = ps.frames.last;
    r.patch_size = ps.patch_size;
    r.independent = independent;
    r.mflm_version = kMflmVersion;
    // the groups patches are placed by: every rigid group, and a deforming mesh's one (its other
    // frames' groups hold its shape for the engine only), numbered in order; so the file's
    // groups are the same whichever frames were solved
    std::vector<std::int32_t> file_group(ps.groups.size(), -1);
    for (std::int32_t g : ps.group)
        if (g >= 0) file_group[std::size_t(g)] = 0;
    for (const auto& m : ps.meshes)
        if (m.group >= 0) file_group[std::size_t(m.group)] = 0;
    std::int32_t used = 0;
    for (auto& g : file_group)
        if (g == 0) g = used++;
    const auto placed_by = [&](std::int32_t g) { return g < 0 ? -1 : file_group[std::size_t(g)]; };
    for (const auto& m : ps.meshes) r.meshes.push_back({m.name, m.node, m.first, m.count, placed_by(m.group)});
    r.patches.resize(ps.patch_count());
    for (std::size_t p = 0; p < ps.patch_count(); ++p) {
        AnimationPatch& rp = r.patches[p];
        rp.area = ps.area[p];
        rp.normal = ps.normal[p];
        rp.reflectance = ps.reflectance[p];
        rp.emission = ps.emission[p];
        rp.group = placed_by(ps.group[p]);
        rp.n_corners = static_cast<std::uint32_t>(ps.polygon[p].n_corners);
        for (int c = 0; c < 4; ++c)  // a triangle's fourth corner is written as zeros, never as what memory held
            rp.corners[c] = c < ps.polygon[p].n_corners ? ps.polygon[p].corners[static_cast<std::size_t>(c)] : glm::vec3(0.0f);
    }
    if (ps.deformed.rows() > 0) {
        r.deformed_row = ps.deformed.row;
        r.deformed_corners = ps.deformed.corners;
    }
    for (std::size_t gi = 0; gi < ps.groups.size(); ++gi) {  // (its transforms per state, written per frame)
        if (file_group[gi] < 0) continue;
        const MotionGroup& g = ps.tables_of(gi);
        r.group_nodes.push_back(g.node);
        std::vector<float> fw;
        for (int f = 0; f < ps.frames.count(); ++f) {
            const MfAffine& a = g.forward[ps.states.of_frame.empty() ? std::size_t(f) : ps.states.of_frame[std::size_t(f)]];
            fw.insert(fw.end(), a.m, a.m + 12);
        }
        r.group_forward.push_back(std::move(fw));
    }
    if (!ps.states.first_frame.empty() && !ps.states.every_frame_its_own()) {
        r.frame_solution = ps.states.of_frame;
        r.solutions = std::uint32_t(ps.states.count());
    }
    if (ps.cover.size() == ps.patch_count() &&
        std::any_of(ps.cover.begin(), ps.cover.end(), [](std::uint8_t c) { return c != 0; }))
        r.cover = ps.cover;
    r.error_batches = static_cast<std::uint32_t>(chains.solved);
    index_patch_vertices(r);
    // cameras: every node carrying one, with its world transform at every frame
    std::vector<std::vector<glm::mat4>> world;
    for (int f = ps.frames.first; f <= ps.frames.last; ++f)
        world.push_back(scene.world_matrices(ps.frames.time(f)));
    for (std::size_t n = 0; n < scene.nodes.size(); ++n) {
        int ci = scene.nodes[n].camera;
        if (ci < 0) continue;
        const Camera& pc = scene.cameras[std::size_t(ci)];
        AnimationCamera c;
        c.name = scene.nodes[n].name;
        c.camera_name = pc.name;
        c.node = static_cast<std::int32_t>(n);
        c.yfov = pc.yfov;
        c.aspect = pc.aspect;
        c.znear = pc.znear;
        c.zfar = pc.zfar;
        c.orthographic = pc.orthographic;
        c.xmag = pc.xmag;
        c.ymag = pc.ymag;
        for (const auto& w : world)
            for (int row = 0; row < 3; ++row)
                for (int col = 0; col < 4; ++col) c.world.push_back(w[n][col][row]);
        r.cameras.push_back(std::move(c));
    }
    return r;
}

namespace {

// r was begun (make_radani_scene) with the options sol was solved with
void check_answers_fit(const RadiosityAnimation& r, const Solution& sol) {
    MFLM_CHECK(r.part.chains == std::uint64_t(sol.error_batches) && r.part.first_chain == sol.first_chain &&
                   r.part.chains_total == sol.chains_total && r.lines == sol.lines && r.seed == sol.seed &&
                   r.patches.size() == sol.patches,
               "a solution's chains, lines or patches are not those its file was begun with");
}

}  // namespace

RadiosityAnimation make_radani(const Scene& scene, const PatchScene& ps, const Solution& sol, const SolveOptions& opt,
                               const FrameRange& whole) {
    RadiosityAnimation r = make_radani_scene(scene, ps, opt, whole);
    check_answers_fit(r, sol);
    r.radiosity = sol.radiosity;
    r.standard_error = sol.standard_error;
    return r;
}

void move_answers(RadiosityAnimation& r, Solution& sol) {
    check_answers_fit(r, sol);
    r.radiosity = std::move(sol.radiosity);
    r.standard_error = std::move(sol.standard_error);
    r.chain_radiosity = std::move(sol.chain_radiosity);
}

namespace {

// What the solve is about to do, on stderr: the scene's warnings, its patches and groups, its
// repeated frames, its bundles.
void print_notes(const SolveJob& job, const Scene& scene, const PatchScene& ps, const std::vector<std::string>& warnings) {
    for (const auto& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    std::fprintf(stderr, "%s: %zu patches (patch size %g%s), %zu motion groups, frames %d-%d\n", scene.name.c_str(),
                 ps.patch_count(), double(ps.patch_size), job.patch_size > 0.0f ? "" : ", default from the scene size",
                 ps.groups.size(), ps.frames.first, ps.frames.last);
    if (ps.state_count() < ps.frames.count())
        std::fprintf(stderr, "frames: %d distinct states; %d frames repeat an earlier one and share its solution\n",
                     ps.state_count(), ps.frames.count() - ps.state_count());
    if (job.solve.lines_from == LineSource::Bundles) {
        const std::uint32_t side = bundle_side_of(job.solve, ps);
        std::fprintf(stderr, "lines: parallel bundles of %u x %u%s\n", side, side,
                     job.solve.bundle_side > 0 ? "" : " (cells about a patch wide)");
    }
}

// --profile: seconds per stage, counts, memory, device.
void write_profile(const std::string& path, const SolveJobResult& res, double io) {
    const auto& t = res.solution.times;
    const auto& c = res.solution.counts;
    nlohmann::json doc = {
        {"stages",
         {{"line_generation", t.line_generation}, {"intersect", t.intersect}, {"merge", t.merge},
          {"transfer", t.transfer}, {"first_shot", t.first_shot}, {"io", io}}},
        {"counts",
         {{"lines", c.lines}, {"hits", c.static_hits + c.dynamic_hits}, {"dynamic_hits", c.dynamic_hits},
          {"first_shot_rays", c.first_shot_rays}, {"sends", c.sends}, {"overflow_lines", c.overflow_lines}}},
        {"memory", {{"counter_bytes", res.solution.counter_bytes}, {"peak_rss_bytes", peak_rss_bytes()}}},
        {"device", res.device_name},
        {"frames", res.solution.frames.count()},
        {"states", res.radani.solution_count()},  // (the distinct frames solved)
        {"patches", res.solution.patches}};
    write_text_atomically(path, "the profile", doc.dump(1) + "\n");
}

// The frames solved together: --group's, or the knee's (--group auto), within the memory plan; a
// resumed solve the plan cut goes on in its checkpoint's groups.
void choose_group(const SolveJob& job, const PatchScene& ps, ClContext& cl, const MemoryPlan& memory,
                  const Checkpoint* resume, SolveOptions& opt) {
    if (job.group_auto && !opt.independent && !resume) {
        opt.group = estimate_group_knee(cl, ps, opt, memory.limit > 0 ? memory.group : 0);
        if (!job.quiet)
            std::fprintf(stderr, "group: the cost per frame levels off at %d frames solved together\n",
                         opt.group);
    }
    const int wanted = requested_group(ps, opt);
    if (resume && !opt.independent && resume->group > 0 && resume->group < wanted) {
        // a solve the plan cut into groups goes on in its checkpoint's groups (what the process
        // holds, and so the plan, varies run to run)
        opt.group = resume->group;
        if (!job.quiet && memory.limit > 0 && opt.group > memory.group)
            std::fprintf(stderr, "memory: going on in the checkpoint's groups of %d frames, over this run's plan of %d "
                         "(--memory-limit %s)\n", opt.group, memory.group, gigabytes(memory.limit).c_str());
    } else if (memory.limit > 0 && wanted > memory.group) {
        opt.group = memory.group;
        if (!job.quiet)
            std::fprintf(stderr, "memory: %d frames together need about %s, over the %s limit (--memory-limit): "
                         "solving in groups of %d frames, each with the same lines (the same answer)\n",
                         wanted, gigabytes(memory.need(wanted)).c_str(), gigabytes(memory.limit).c_str(), opt.group);
    }
}

// The device `spec` opened on a thread of its own while the caller goes on (reading and meshing
// the scene: PoCL's start is loading LLVM), and the solve's programs loaded there once the
// caller says the scene will be solved (build(): on a cold cache they compile for seconds). One
// dropped before that waits for the device's start alone, so a mistake in the scene is said at
// once. What the thread throws, take() throws.
class DeviceStart {
public:
    explicit DeviceStart(const std::string& spec) {
        std::shared_future<bool> go = go_.get_future().share();
        opening_ = run_beside([spec, go] {
            ClContext c(spec);
            if (go.get()) LineBatcher::build_programs(c);
            return c;
        });
    }
    ~DeviceStart() { say(false); }  // (then opening_'s destruction waits for the thread)
    void build() { say(true); }
    ClContext take() {
        build();
        return opening_.get();
    }

private:
    void say(bool go) {
        if (said_) return;
        said_ = true;
        go_.set_value(go);
    }
    std::promise<bool> go_;
    bool said_ = false;
    std::future<ClContext> opening_;  // (destroyed first)
};

// The bytes an animation's tables hold (its scene part: patches, vertices, groups, cameras, rows)
std::uint64_t animation_bytes(const RadiosityAnimation& r) {
    std::uint64_t n = r.patches.capacity() * sizeof(AnimationPatch) + r.vertices.capacity() * sizeof(r.vertices[0]) +
                      r.corner_vertex.capacity() * sizeof(r.corner_vertex[0]) + r.cover.capacity() +
                      r.deformed_row.capacity() * sizeof(r.deformed_row[0]) +
                      r.deformed_corners.capacity() * sizeof(r.deformed_corners[0]) +
                      r.frame_solution.capacity() * sizeof(r.frame_solution[0]);
    for (const auto& g : r.group_forward) n += g.capacity() * sizeof(float);
    for (const auto& c : r.cameras) n += c.world.capacity() * sizeof(float);
    return n;
}

// --resume: the checkpoint to go on from (none yet: solved from the start); it fixes the group
// (an estimate would be timed anew).
std::optional<Checkpoint> checkpoint_to_resume(const SolveJob& job, SolveOptions& opt) {
    std::optional<Checkpoint> resume;
    if (!job.resume) return resume;
    if (job.checkpoint_path.empty()) throw UsageError("--resume needs an output to resume");
    if (std::filesystem::exists(job.checkpoint_path)) {
        resume = read_checkpoint(job.checkpoint_path);
        if (job.group_auto && !opt.independent) opt.group = resume->group;
    } else if (!job.quiet) {
        std::fprintf(stderr, "resume: no checkpoint %s; solving from the start\n", job.checkpoint_path.c_str());
    }
    return resume;
}

}  // namespace

SolveJobResult run_solve_job(const SolveJob& job) {
    auto t0 = std::chrono::steady_clock::now();
    // (here, not where the options are read: `mflm submit` reads them too, and its tasks take
    // the environment it hands sbatch)
    set_cpu_device_threads(job.solve.threads);
    const std::uint64_t limit = job.memory_limit > 0 ? job.memory_limit : default_memory_limit_bytes();
    // the device's start, the critical path of a small solve, from the first moment: beside the
    // scene's read, unless a check before meshing reads the resident set (which it would then
    // hold in part); its programs once the file is read and its frames checked (a mistake in
    // either never waits for a cold cache's builds; one in meshing does)
    const bool check_before_meshing = limit > 0 && job.patch_size > 0.0f;
    std::optional<DeviceStart> device;
    if (!check_before_meshing) device.emplace(job.device);
    std::vector<std::string> warnings;
    Scene scene = load_gltf_scene(job.scene_path, &warnings, job.scene_choice);
    double io = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    FrameRange frames = select_frames(scene, job.first_frame, job.last_frame, job.fps);
    const int copies = table_copies(!job.checkpoint_path.empty(),
                                    job.resume && !job.checkpoint_path.empty() && std::filesystem::exists(job.checkpoint_path));
    if (check_before_meshing)  // a fine cut too big for the machine: said before meshing
        refuse_unless_one_frame_fits(plan_before_meshing(scene, frames, job.patch_size, job.solve, limit,
                                                         current_rss_bytes(), copies),
                                     0);
    if (!device) device.emplace(job.device);
    device->build();
    // meshed over the whole animation, then cut to the frames asked for: a part of the frames is
    // solved exactly as the whole is (the same patches, line space and lights)
    // (frames past the animation's end hold its last pose: meshing them too changes nothing)
    const FrameRange whole = whole_animation(scene, frames);
    FrameRange meshed = whole;
    meshed.last = std::max(whole.last, frames.last);
    PatchScene ps = prepare_patch_scene(scene, meshed, job.patch_size, &warnings, &frames);
    keep_distinct_states(ps);
    if (!job.quiet) print_notes(job, scene, ps, warnings);
    // the output's scene part (most of a few-frame file) made while the device opens and written
    // while the solve runs; only the answers are left for the end
    SolveJobResult res;
    res.radani = make_radani_scene(scene, ps, job.solve, whole);
    std::optional<RadaniWriter> out;
    std::future<void> writing;  // (declared after out: joined before out is destroyed)
    if (!job.output_path.empty()) {
        out.emplace(job.output_path);
        writing = run_beside([&out, &r = std::as_const(res.radani)] { out->write_scene(r); });
    }
    // the memory plan before any big table: refused here, before the solve, when not even one
    // frame fits (the device taken first, so the resident bytes hold the whole runtime's start)
    ClContext cl = device->take();
    // (the animation's scene part is resident already: the plan counts it as the patches' records)
    const std::uint64_t rss = current_rss_bytes(), made = std::min(animation_bytes(res.radani), rss);
    const MemoryPlan memory = plan_memory(ps, job.solve, limit, runtime_excluded(rss - made), copies);
    if (memory.limit > 0) refuse_unless_one_frame_fits(memory, ps.patch_count());
    res.device_name = cl.device_name();
    res.seconds_prepare =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    SolveOptions opt = job.solve;
    opt.memory_limit = memory.limit;
    std::optional<Checkpoint> resume = checkpoint_to_resume(job, opt);
    choose_group(job, ps, cl, memory, resume ? &*resume : nullptr, opt);
    res.group = opt.independent ? 1 : opt.group;
    const std::uint64_t fingerprint = solve_fingerprint(
        scene.content_hash, frames, ps.patch_size, ps.patch_count(), opt, res.group);
    if (resume) {
        if (resume->fingerprint != fingerprint)
            throw InputError(job.checkpoint_path +
                             ": the checkpoint was made from another scene or other options "
                             "(lines, seed, frames, patch size, first shot, error batches, group or "
                             "--memory-limit, transfer); give the same ones, or solve without --resume");
        opt.resume = &resume->state;
        if (!job.quiet)
            std::fprintf(stderr, "resume: going on from %s\n", job.checkpoint_path.c_str());
    }
    Progress progress(job.solve.independent ? "solve (independent)" : "solve");
    if (!job.quiet) opt.progress = [&](double f) { progress.update(f); };
    std::optional<InterruptGuard> guard;
    if (!job.checkpoint_path.empty()) {
        guard.emplace();
        auto last = std::chrono::steady_clock::now();
        opt.at_boundary = [&](const std::function<SolverCheckpoint()>& snapshot) {
            const auto now = std::chrono::steady_clock::now();
            const bool due = job.checkpoint_every > 0.0 &&
                             std::chrono::duration<double>(now - last).count() >= job.checkpoint_every;
            if (!due && !interrupt_requested()) return;
            const auto dir = std::filesystem::path(job.checkpoint_path).parent_path();
            std::error_code ec;
            if (!dir.empty()) std::filesystem::create_directories(dir, ec);
            write_checkpoint({fingerprint, res.group, snapshot()}, job.checkpoint_path);
            last = std::chrono::steady_clock::now();
            if (interrupt_requested()) {
                if (!job.quiet) progress.stop();
                throw Interrupted(std::string(interrupt_signal() == SIGTERM ? "terminated" : "interrupted") +
                                  ": the solve so far is saved in " + job.checkpoint_path +
                                  "; add --resume to the same command to go on");
            }
        };
    }
    res.solution = solve(cl, ps, opt);
    if (!job.quiet) progress.finish();
    auto t_write = std::chrono::steady_clock::now();
    if (writing.valid()) writing.get();  // (the scene part is read until then)
    move_answers(res.radani, res.solution);  // (one copy of them, memory_plan.h)
    if (out) out->finish(res.radani);
    io += std::chrono::duration<double>(std::chrono::steady_clock::now() - t_write).count();
    // the output is whole: the checkpoint is no longer needed (mflm run removes it after writing)
    if (!job.output_path.empty() && !job.checkpoint_path.empty()) {
        std::error_code ec;
        std::filesystem::remove(job.checkpoint_path, ec);
    }
    res.seconds_io = io;
    if (!job.profile_path.empty()) write_profile(job.profile_path, res, io);
    res.seconds_total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (job.leave_device_open) ClContext::leave_open(std::move(cl));
    return res;
}

}  // namespace mflm
