// submit_job.h — a solve as a Slurm job array (what `mflm submit` does): OUT.radani.slurm/ holds
// the array's task script (each task solves one part into parts/), the merge job's script (and a
// render array's), a README on rerunning a failed task; sbatch submits the array, then the merge
// with a dependency on it.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace mflm {

struct SubmitJob {
    std::string mflm_path;    // the program the tasks run (absolute)
    std::string scene_path;   // absolute
    std::string output_path;  // the merged .radani (absolute)
    int tasks = 1;
    bool by_chains = false;          // split the chains (every frame in each task), else the frames
    int first_frame = 0, last_frame = 0;  // the solve's frames
    std::uint64_t chains = 1;        // the chains the solve's lines make
    std::vector<std::string> solve_args;  // the solve options as given (no --frames, no --chains)
    bool threads_given = false;      // else a task takes --threads from SLURM_CPUS_PER_TASK
    std::string partition, time;
    std::vector<std::string> sbatch_args;  // passed to every sbatch
    std::string render_dir;                // non-empty: a render array after the merge
    std::vector<std::string> render_args;
    bool render_movie = false;             // the render is one movie: one task, not an array of blocks
    bool dry_run = false;  // write the scripts, print the sbatch commands, submit nothing
    bool wait = false;     // return when the last job (merge, or render) has finished
};

struct SubmitResult {
    std::string dir;                   // OUT.radani.slurm
    std::vector<std::string> commands;  // the sbatch command lines, as a shell would take them
    std::string array_id, merge_id, render_id;  // empty under dry_run
    int exit_code = 0;                 // --wait: the last job's (1 when it was cancelled)
    std::string final_state;           // --wait: its Slurm state when not COMPLETED (CANCELLED, FAILED)
    std::string failed_job;            // --wait: "task array", "merge" or "render": whose outcome it is
};

// Writes the scripts and submits them. Throws EnvironmentError when sbatch is not on the PATH
// (not under dry_run) or refuses the job, UsageError for more tasks than frames or chains.
SubmitResult run_submit_job(const SubmitJob& job);

}  // namespace mflm
