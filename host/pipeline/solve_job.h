// solve_job.h — scene file in, .radani out: load, mesh, solve, write (what `mflm solve` does).
#pragma once
#include <optional>
#include <string>

#include "engine/solver.h"
#include "io/radani.h"
#include "scene/scene.h"

namespace mflm {

struct SolveJob {
    std::string scene_path;
    std::string scene_choice;     // the glTF scene (index or name); empty: the file's default
    std::string output_path;      // empty: do not write
    std::optional<int> first_frame, last_frame;
    float fps = 24.0f;
    float patch_size = 0.0f;      // 0: default from the scene size
    std::string device;
    bool quiet = false;           // no progress or notes on stderr
    bool group_auto = false;      // estimate the knee and solve in groups of that many frames
    std::string profile_path;     // write seconds per stage and counts as JSON (empty: none)
    // the checkpoint (empty: none), written every checkpoint_every seconds (0: only when
    // interrupted) and removed once the output is in place
    std::string checkpoint_path;
    double checkpoint_every = 60.0;
    bool resume = false;          // go on from checkpoint_path when it exists
    std::uint64_t memory_limit = 0;  // bytes the solve may use; 0: default_memory_limit_bytes()
    // the caller ends the process soon after (the CLI): the device is left open, not released
    // (ClContext::leave_open)
    bool leave_device_open = false;
    SolveOptions solve;
};

struct SolveJobResult {
    Solution solution;  // its counts, times and layout; its answers are moved into radani
    RadiosityAnimation radani;
    double seconds_total = 0.0;
    double seconds_prepare = 0.0;
    double seconds_io = 0.0;  // reading the scene and writing the .radani
    std::string device_name;
    int group = 0;  // frames solved together per pass (0: all)
};

// Frames of a scene from optional bounds: defaults are the scene's own range; throws UsageError
// for an empty or reversed range.
FrameRange select_frames(const Scene& scene, std::optional<int> first, std::optional<int> last,
                         float fps);

// The scene's whole animation, frames 0 .. its end, over which a solve of any `frames` is meshed
// (and on to frames.last, past the end), so every part of it meshes alike and merges exactly
// (mflm merge); an animation too long to solve whole: frames 0 .. frames.last.
FrameRange whole_animation(const Scene& scene, const FrameRange& frames);

// Builds the .radani representation of a solution.
// (its part: of `whole` frames, with opt's options and sol's chains)
RadiosityAnimation make_radani(const Scene& scene, const PatchScene& ps, const Solution& sol, const SolveOptions& opt,
                               const FrameRange& whole);
// The same in two steps: everything but the answers, known before the solve (its part: the
// chains opt solves), so it can be written while the solve runs (RadaniWriter); then the
// solution's answers moved in (they must be of that solve: else InternalError).
RadiosityAnimation make_radani_scene(const Scene& scene, const PatchScene& ps, const SolveOptions& opt,
                                     const FrameRange& whole);
void move_answers(RadiosityAnimation& r, Solution& sol);

SolveJobResult run_solve_job(const SolveJob& job);

}  // namespace mflm
