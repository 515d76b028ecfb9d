// submit_job.cpp — the array's parts (even blocks of frames or chains), its scripts, and the
// sbatch calls that chain the array, the merge and the render.
#include "pipeline/submit_job.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <functional>
#include <sstream>

#include "engine/solve_parts.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace mflm {
namespace {

namespace fs = std::filesystem;

// One word for a POSIX shell.
std::string quoted(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string joined(const std::vector<std::string>& words) {
    std::string out;
    for (const auto& w : words) out += (out.empty() ? "" : " ") + quoted(w);
    return out;
}

// The program on the PATH, or empty.
std::string on_path(const std::string& name) {
    const char* path = std::getenv("PATH");
    std::stringstream dirs(path ? path : "");
    std::string dir;
    while (std::getline(dirs, dir, ':')) {
        const fs::path p = fs::path(dir.empty() ? "." : dir) / name;
        if (::access(p.c_str(), X_OK) == 0 && !fs::is_directory(p)) return p.string();
    }
    return {};
}

std::string range_text(std::uint64_t a, std::uint64_t b) { return std::to_string(a) + "-" + std::to_string(b); }

// The case arms of a task script: task k's own words (its --frames or --chains).
std::string task_cases(const std::vector<Block>& blocks, const char* option) {
    std::string out;
    for (std::size_t k = 0; k < blocks.size(); ++k)
        out += "  " + std::to_string(k) + ") part=(" + option + " " + range_text(blocks[k].first, blocks[k].last) + ") ;;\n";
    return out;
}

// One #SBATCH line: the option's value double-quoted, its backslashes and quotes escaped (sbatch
// reads them so; a path may hold spaces). An option without `=` goes as it is.
std::string sbatch_line(const std::string& arg) {
    if (arg.find('\n') != std::string::npos)
        throw UsageError("submit: '" + arg + "' holds a newline, which a job script cannot carry");
    const auto eq = arg.find('=');
    if (eq == std::string::npos) {
        if (arg.find_first_of("#\"\\") != std::string::npos)
            throw UsageError("submit: '" + arg + "': give an option's value after '=' (--sbatch=--comment=TEXT)");
        return "#SBATCH " + arg + "\n";
    }
    std::string value;
    for (char c : arg.substr(eq + 1)) value += c == '"' || c == '\\' ? std::string("\\") + c : std::string(1, c);
    return "#SBATCH " + arg.substr(0, eq + 1) + "\"" + value + "\"\n";
}

// A script's head: its name and log, then every job's settings (--partition, --time, --sbatch),
// kept in the script so that a task run again alone gets them too.
std::string script_head(const SubmitJob& job, const std::string& name, const std::string& log, const std::string& what) {
    std::string head = "#!/bin/bash\n" + sbatch_line("--job-name=" + name) + sbatch_line("--output=" + log);
    if (!job.partition.empty()) head += sbatch_line("--partition=" + job.partition);
    if (!job.time.empty()) head += sbatch_line("--time=" + job.time);
    for (const auto& a : job.sbatch_args) head += sbatch_line(a);
    return head + "# " + what + " (written by mflm submit)\nset -euo pipefail\n";
}

struct Scripts {
    std::string task, merge, render, readme;
};

Scripts make_scripts(const SubmitJob& job, const std::string& dir, const std::vector<Block>& blocks,
                     const std::vector<Block>& frame_blocks) {
    const std::string stem = fs::path(job.output_path).stem().string();
    const std::string n = std::to_string(blocks.size());
    Scripts s;
    std::vector<std::string> solve = {job.mflm_path, "solve", job.scene_path};
    if (job.by_chains) {  // (by frames, each task's own --frames)
        solve.push_back("--frames");
        solve.push_back(range_text(std::uint64_t(job.first_frame), std::uint64_t(job.last_frame)));
    }
    solve.insert(solve.end(), job.solve_args.begin(), job.solve_args.end());
    s.task = script_head(job, "mflm-" + stem, dir + "/logs/task_%a.log",
                         "task K of this array solves part K of the solve into parts/part_K.radani") +
             "case \"${SLURM_ARRAY_TASK_ID:?run this script with sbatch --array}\" in\n" +
             task_cases(blocks, job.by_chains ? "--chains" : "--frames") +
             "  *) echo \"task $SLURM_ARRAY_TASK_ID is not one of this solve's 0-" + std::to_string(blocks.size() - 1) +
             "\" >&2; exit 2 ;;\nesac\nthreads=()\n" +
             (job.threads_given ? "" : "if [ -n \"${SLURM_CPUS_PER_TASK:-}\" ]; then threads=(--threads \"$SLURM_CPUS_PER_TASK\"); fi\n") +
             "# --resume: a task requeued or run again goes on from its checkpoint (parts/part_K.radani.partial)\n"
             "exec " + joined(solve) + " -o " + quoted(dir + "/parts/part_") + "\"$SLURM_ARRAY_TASK_ID\".radani \"${part[@]}\" "
             "${threads[@]+\"${threads[@]}\"} --resume\n";
    std::vector<std::string> merge = {job.mflm_path, "merge"};
    for (std::size_t k = 0; k < blocks.size(); ++k) merge.push_back(dir + "/parts/part_" + std::to_string(k) + ".radani");
    merge.insert(merge.end(), {"-o", job.output_path, "--frames",
                               range_text(std::uint64_t(job.first_frame), std::uint64_t(job.last_frame))});
    s.merge = script_head(job, "mflm-" + stem + "-merge", dir + "/logs/merge.log", "merges the array's parts") + "exec " +
              joined(merge) + "\n";
    if (!job.render_dir.empty()) {
        std::vector<std::string> render = {job.mflm_path, "render", job.output_path, "-o", job.render_dir};
        render.insert(render.end(), job.render_args.begin(), job.render_args.end());
        s.render = script_head(job, "mflm-" + stem + "-render", dir + "/logs/render_%a.log",
                               "task K of this array renders block K of the frames") +
                   "case \"${SLURM_ARRAY_TASK_ID:?run this script with sbatch --array}\" in\n" +
                   task_cases(frame_blocks, "--frames") +
                   "  *) echo \"task $SLURM_ARRAY_TASK_ID is not one of this render's\" >&2; exit 2 ;;\nesac\n"
                   "exec " + joined(render) + " \"${part[@]}\"\n";
    }
    s.readme = "mflm submit: " + n + " tasks solve " + job.scene_path + " by " + (job.by_chains ? "chains" : "frames") +
               " into parts/, then merge.sh writes " + job.output_path +
               ".\nLogs are in logs/. A task that failed (logs/task_K.log) is run again alone, then the merge\n"
               "after it (from this folder):\n"
               "    sbatch --dependency=afterok:$(sbatch --parsable --array=K task.sh) merge.sh\n"
               "(the task goes on from its checkpoint, parts/part_K.radani.partial, where it was cut off).\n";
    return s;
}

// Runs a command line, handing each line of its output to `line` as soon as it comes (sbatch
// --parsable: the job id first); returns the exit code.
int run_command(const std::string& command, const std::function<void(const std::string&)>& line) {
    std::fflush(nullptr);
    FILE* p = ::popen(command.c_str(), "r");
    if (!p) throw EnvironmentError("cannot run " + command);
    char buf[4096];
    while (std::fgets(buf, sizeof buf, p)) {
        std::string l(buf);
        while (!l.empty() && (l.back() == '\n' || l.back() == '\r')) l.pop_back();
        if (!l.empty()) line(l);
    }
    const int status = ::pclose(p);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Where a job (every task of an array) stands, from scontrol.
struct JobOutcome {
    bool known = false, done = true;
    int code = 0;       // 0 when every task COMPLETED; else the worst exit code, or 1
    std::string state;  // the first state that is not COMPLETED
};

JobOutcome job_outcome(const std::string& id) {
    static const char* const kEnded[] = {"COMPLETED", "FAILED",   "CANCELLED",     "TIMEOUT", "NODE_FAIL",
                                         "PREEMPTED", "BOOT_FAIL", "DEADLINE", "OUT_OF_MEMORY", "REVOKED",
                                         "SPECIAL_EXIT"};
    JobOutcome o;
    run_command("scontrol show job -o " + quoted(id) + " 2>/dev/null", [&](const std::string& l) {
        const auto at = l.find("JobState="), ex = l.find("ExitCode=");
        if (at == std::string::npos) return;
        o.known = true;
        std::string js = l.substr(at + 9, l.find(' ', at) - at - 9);
        // a job waiting on a dependency that failed never runs (where the site drops
        // --kill-on-invalid-dep it stays pending): it has ended, unsuccessfully
        if (js == "PENDING" && l.find("Reason=DependencyNeverSatisfied") != std::string::npos) js = "DependencyNeverSatisfied";
        else if (std::find(std::begin(kEnded), std::end(kEnded), js) == std::end(kEnded)) o.done = false;
        if (js == "COMPLETED") return;
        if (o.state.empty()) o.state = js;
        // (a job cancelled because a task it depends on failed ends with exit code 0)
        const int exit = ex == std::string::npos ? 0 : std::atoi(l.c_str() + ex + 9);
        o.code = std::max(o.code, exit > 0 ? exit : 1);
    });
    return o;
}

// Polls the job until every task has ended (1 s, growing to 10 s between looks).
JobOutcome wait_for(const std::string& id) {
    double pause = 1.0;
    for (int unknown = 0;;) {
        const JobOutcome o = job_outcome(id);
        if (!o.known && ++unknown >= 5)  // (a busy slurmctld may miss a look or two)
            throw EnvironmentError("submit --wait: Slurm does not know job " + id + " (scontrol show job)");
        if (o.known && o.done) return o;
        ::usleep(useconds_t(pause * 1e6));
        pause = std::min(10.0, pause * 1.5);
    }
}

}  // namespace

SubmitResult run_submit_job(const SubmitJob& job) {
    MFLM_CHECK(job.tasks >= 1 && job.last_frame >= job.first_frame, job.tasks << " tasks");
    const std::uint64_t frames = std::uint64_t(job.last_frame - job.first_frame + 1);
    if (!job.by_chains && std::uint64_t(job.tasks) > frames)
        throw UsageError("--tasks " + std::to_string(job.tasks) + ": the solve has " + std::to_string(frames) +
                         " frames; give at most that many tasks, or --by chains");
    if (job.by_chains && std::uint64_t(job.tasks) > job.chains)
        throw UsageError("--tasks " + std::to_string(job.tasks) + " --by chains: the solve's lines make " +
                         std::to_string(job.chains) + " chains (at most --error-batches, each of at least 125k "
                         "lines); give at most that many tasks, more --lines or --error-batches, or --by frames");
    const std::string sbatch = job.dry_run ? "sbatch" : on_path("sbatch");
    if (sbatch.empty())
        throw EnvironmentError("submit: sbatch is not on the PATH (Slurm's client: apt-get install slurm-client); "
                               "--dry-run writes the scripts without it");
    if (job.wait && !job.dry_run && on_path("scontrol").empty())
        throw EnvironmentError("submit --wait: scontrol is not on the PATH (Slurm's client); submit without --wait");
    for (const std::string& p : {job.output_path, job.render_dir})
        if (p.find_first_of("%\n") != std::string::npos)
            throw UsageError("submit: " + p + " holds a % (Slurm's file name pattern) or a newline; choose another path");
    const std::vector<Block> frame_blocks =
        split_evenly(std::uint64_t(job.first_frame), std::uint64_t(job.last_frame), std::uint64_t(job.tasks));
    const std::vector<Block> blocks = job.by_chains ? split_evenly(0, job.chains - 1, std::uint64_t(job.tasks)) : frame_blocks;
    const std::vector<Block> render_blocks =
        job.render_movie ? split_evenly(std::uint64_t(job.first_frame), std::uint64_t(job.last_frame), 1) : frame_blocks;
    SubmitResult res;
    res.dir = job.output_path + ".slurm";
    std::error_code ec;
    fs::create_directories(res.dir, ec);
    for (const char* sub : {"parts", "logs"}) {  // a new submit solves anew: no part of an earlier one stays
        fs::remove_all(fs::path(res.dir) / sub, ec);
        fs::create_directories(fs::path(res.dir) / sub, ec);
    }
    if (!fs::is_directory(fs::path(res.dir) / "parts"))
        throw EnvironmentError(res.dir + ": cannot create the job's directory");
    const Scripts s = make_scripts(job, res.dir, blocks, render_blocks);
    write_text_atomically(res.dir + "/task.sh", "the task script", s.task);
    write_text_atomically(res.dir + "/merge.sh", "the merge script", s.merge);
    if (!s.render.empty()) write_text_atomically(res.dir + "/render.sh", "the render script", s.render);
    write_text_atomically(res.dir + "/README", "the job's README", s.readme);

    const bool render = !s.render.empty();
    auto line = [&](const std::string& deps, const std::string& array, const std::string& script) {
        return quoted(sbatch) + " --parsable" + array + deps + " " + quoted(res.dir + "/" + script);
    };
    const std::string array = " --array=0-" + std::to_string(blocks.size() - 1);
    const std::string after = " --kill-on-invalid-dep=yes --dependency=afterok:";
    if (job.dry_run) {
        res.commands = {line("", array, "task.sh"), line(after + "<array job id>", "", "merge.sh")};
        if (render)
            res.commands.push_back(line(after + "<merge job id>", " --array=0-" + std::to_string(render_blocks.size() - 1),
                                        "render.sh"));
        return res;
    }
    auto submit = [&](const std::string& command, std::string& id) {
        res.commands.push_back(command);
        const int code = run_command(command, [&](const std::string& out) {
            // --parsable: "id" or "id;cluster" (a site's banner lines are not it)
            const std::string first = out.substr(0, out.find(';'));
            if (id.empty() && !first.empty() && first.find_first_not_of("0123456789") == std::string::npos) id = first;
        });
        if (id.empty() || code != 0) {
            std::string queued;
            if (!res.merge_id.empty())
                queued = "; merge job " + res.merge_id + " is queued without its render: submit " + res.dir +
                         "/render.sh after it (sbatch --dependency=afterok:" + res.merge_id + " render.sh)";
            else if (!res.array_id.empty())
                queued = "; array job " + res.array_id + " is queued without its merge: submit " + res.dir +
                         "/merge.sh after it (sbatch --dependency=afterok:" + res.array_id + " merge.sh), or scancel " +
                         res.array_id;
            throw EnvironmentError("submit: sbatch failed (exit " + std::to_string(code) + "): " + command + queued);
        }
        std::fprintf(stdout, "%s\n", id.c_str());
        std::fflush(stdout);
    };
    submit(line("", array, "task.sh"), res.array_id);
    submit(line(after + res.array_id, "", "merge.sh"), res.merge_id);
    if (render) submit(line(after + res.merge_id, " --array=0-" + std::to_string(render_blocks.size() - 1), "render.sh"), res.render_id);
    if (job.wait) {
        // the last job's outcome; one cancelled because a job before it failed is that job's
        JobOutcome o = wait_for(render ? res.render_id : res.merge_id);
        res.failed_job = render ? "render" : "merge";
        if (o.code != 0) {
            const std::vector<std::pair<std::string, std::string>> before = {{"task array", res.array_id},
                                                                             {"merge", res.merge_id}};
            for (const auto& [name, id] : before) {
                const JobOutcome b = job_outcome(id);
                if (b.known && b.code != 0) {
                    o = b;
                    res.failed_job = name;
                    break;
                }
            }
        }
        res.exit_code = o.code;
        res.final_state = o.state;
    }
    return res;
}

}  // namespace mflm
