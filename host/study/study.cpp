// study.cpp — the sweeps of `mflm study`. Every run solves frames first .. first + k - 1 together
// (k = 1 is the independent baseline); errors are measured on every solved frame against the
// reference of that frame.
#include "study/study.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "cl/cl_context.h"
#include "engine/patch_scene.h"
#include "engine/solver.h"
#include "pipeline/solve_job.h"
#include "scene/gltf_scene.h"
#include "study/error_measures.h"
#include "study/figures.h"
#include "study/reference.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/progress.h"

namespace mflm {
namespace {

namespace fs = std::filesystem;

double peak_mib() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;
}

FrameRange first_frames(const FrameRange& all, int k) {
    FrameRange fr = all;
    fr.last = fr.first + k - 1;
    return fr;
}

// The frames together of the sweep: as asked, or 1, 2, 4, ... 60 capped at the scene's frames.
std::vector<int> frames_together_of(const StudyOptions& opt, const FrameRange& all) {
    std::vector<int> together = opt.frames_together;
    if (!together.empty()) return together;
    for (int k : {1, 2, 4, 8, 16, 32, 60}) {
        const int capped = std::min(k, all.count());
        if (std::find(together.begin(), together.end(), capped) == together.end())
            together.push_back(capped);
    }
    if (together.back() < 60 && !opt.quiet)
        std::fprintf(stderr, "study: the scene has %d frame%s from frame %d; frames together up to %d\n",
                     all.count(), all.count() == 1 ? "" : "s", all.first, all.count());
    return together;
}

// Mesh means of the run's frames against the analytic answers: relative RMS and worst.
void measure_against_answers(const std::vector<MeshAnswer>& answers, const Solution& sol,
                             const PatchScene& ps, StudyRow& row) {
    double sum2 = 0.0;
    int n = 0;
    for (const auto& a : answers) {
        const int f = a.frame - ps.frames.first;
        if (f < 0 || f >= ps.frames.count()) continue;
        glm::dvec3 b(0.0);
        double area = 0.0;
        for (std::uint32_t p = a.first; p < a.first + a.count; ++p) {
            const double ar = ps.area[p];
            area += ar;
            for (int c = 0; c < 3; ++c) b[c] += ar * double(sol.radiosity_at(f, p, c));
        }
        const double rel = glm::length(b / area - a.radiosity) / a.scale;
        sum2 += rel * rel;
        row.worst = std::max(row.worst, rel);
        ++n;
    }
    row.rms = n > 0 ? std::sqrt(sum2 / n) : -1.0;
}

// Every patch of the run's frames against the reference's: RMS over frames, worst, flicker.
void measure_against_radiosity(const std::vector<float>& ref, const Solution& sol,
                               const PatchScene& ps, StudyRow& row) {
    const std::size_t P = ps.patch_count();
    const int k = ps.frames.count();
    double sum2 = 0.0, flick = 0.0;
    int nflick = 0;
    for (int f = 0; f < k; ++f) {
        const float* b = sol.radiosity.data() + std::size_t(f) * P * 3;
        const float* r = ref.data() + std::size_t(f) * P * 3;
        const FrameError e = frame_error(b, r, ps.area);
        sum2 += e.rms * e.rms;
        row.worst = std::max(row.worst, e.worst);
        if (f == 0) continue;
        const double fl = flicker(b - P * 3, b, r - P * 3, r, ps.area);
        if (fl >= 0) {
            flick += fl;
            ++nflick;
        }
    }
    row.rms = std::sqrt(sum2 / k);
    row.flicker = nflick > 0 ? flick / nflick : -1.0;
}

// One point of the sweep: a solve of ps's frames, timed and measured.
StudyRow measure_run(ClContext& cl, const PatchScene& ps, const SolveOptions& o,
                     const StudyReference& ref) {
    const auto t0 = std::chrono::steady_clock::now();
    const Solution sol = solve(cl, ps, o);
    StudyRow row;
    row.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    row.rule = o.transfer;
    row.lines = o.lines;
    row.frames_together = ps.frames.count();
    row.seed = o.seed;
    row.per_frame = row.wall / row.frames_together;
    row.first_shot = sol.times.first_shot;
    row.intersect = sol.times.intersect;
    row.merge = sol.times.merge;
    row.transfer = sol.times.transfer;
    row.peak_mib = peak_mib();
    row.counters_mib = double(sol.counter_bytes) / 1048576.0;
    if (!ref.answers.empty()) measure_against_answers(ref.answers, sol, ps, row);
    else measure_against_radiosity(ref.radiosity, sol, ps, row);
    return row;
}

// The largest change grouping makes: ps's frames solved in one pass and in two groups with the
// same lines, max relative difference of B.
double group_jump(ClContext& cl, const PatchScene& ps, SolveOptions o) {
    const Solution one = solve(cl, ps, o);
    o.group = (ps.frames.count() + 1) / 2;
    const Solution two = solve(cl, ps, o);
    double worst = 0.0;
    for (std::size_t i = 0; i < one.radiosity.size(); ++i) {
        const double a = one.radiosity[i], b = two.radiosity[i];
        worst = std::max(worst, std::fabs(a - b) / std::max(1e-9, std::max(std::fabs(a), std::fabs(b))));
    }
    return worst;
}

void write_table(const StudyResult& result, const std::string& scene_name,
                 const std::string& lines_from, const std::string& dir) {
    std::ostringstream out;
    out << "scene,transfer,lines,frames_together,seed,wall_s,time_per_frame_s,first_shot_s,intersect_s,"
           "merge_s,transfer_s,peak_mib,counters_mib,rms_error,worst_error,flicker,reference,"
           "lines_from\n";
    for (const auto& r : result.rows)
        out << scene_name << "," << transfer_rule_name(r.rule) << "," << r.lines << ","
            << r.frames_together << "," << r.seed << "," << r.wall << "," << r.per_frame << ","
            << r.first_shot << "," << r.intersect << "," << r.merge << "," << r.transfer << ","
            << r.peak_mib << "," << r.counters_mib << ","
            << (r.rms >= 0 ? std::to_string(r.rms) : "") << "," << r.worst << ","
            << (r.flicker >= 0 ? std::to_string(r.flicker) : "") << ",\"" << result.reference_kind
            << "\"," << lines_from << "\n";
    write_text_atomically((fs::path(dir) / "study.csv").string(), "the study table", out.str());
}

void write_summary(const StudyResult& result, const std::string& scene_name, const std::string& dir) {
    std::ostringstream out;
    out << "scene " << scene_name << "\nreference " << result.reference_kind << "\n";
    if (result.group_jump >= 0.0)
        out << "group_jump " << result.group_jump
            << "  (max relative change of B when the most frames together are solved in two "
               "groups)\n";
    else
        out << "group_jump n/a  (one frame at most together: no group boundary)\n";
    write_text_atomically((fs::path(dir) / "summary.txt").string(), "the study summary", out.str());
}

}  // namespace

StudyResult run_study(const StudyOptions& opt) {
    MFLM_CHECK(opt.seeds >= 1 && !opt.lines.empty() && !opt.transfers.empty(), "an empty sweep");
    std::error_code ec;
    fs::create_directories(opt.output_dir, ec);
    if (!fs::is_directory(opt.output_dir))
        throw EnvironmentError("-o " + opt.output_dir + ": cannot create the output directory");
    const Scene scene = load_gltf_scene(opt.scene_path, nullptr, opt.scene_choice);
    const FrameRange all = select_frames(scene, opt.first_frame, std::nullopt, opt.fps);
    const std::vector<int> together = frames_together_of(opt, all);
    const int kmax = *std::max_element(together.begin(), together.end());
    const PatchScene ps_span = prepare_patch_scene(scene, first_frames(all, kmax), opt.patch_size);
    set_cpu_device_threads(0);
    ClContext cl(opt.device);
    StudyResult result;
    const StudyReference ref = study_reference(opt, scene, ps_span, cl);
    result.reference_kind = ref.kind;

    std::vector<PatchScene> scenes;
    for (int k : together) scenes.push_back(prepare_patch_scene(scene, first_frames(all, k), opt.patch_size));
    SolveOptions base;
    base.first_shot = opt.first_shot;
    base.lines_from = opt.lines_from;
    base.bundle_side = opt.bundle_side;
    const std::size_t total = opt.transfers.size() * together.size() * opt.lines.size() * std::size_t(opt.seeds);
    Progress pr("study");
    // Seeds outermost: the machine's speed drifts over minutes, so each round of seeds meets the
    // drift at every point alike, and a point's best time over the seeds does not depend on
    // when in the sweep it ran.
    for (int s = 0; s < opt.seeds; ++s)
        for (TransferRule transfer : opt.transfers)
            for (const PatchScene& ps : scenes)
                for (std::uint64_t lines : opt.lines) {
                    SolveOptions o = base;
                    o.lines = lines;
                    o.seed = std::uint64_t(s) + 1;
                    o.transfer = transfer;
                    result.rows.push_back(measure_run(cl, ps, o, ref));
                    if (!opt.quiet) pr.update(double(result.rows.size()) / double(total));
                }
    if (!opt.quiet) pr.finish();

    if (kmax >= 2) {  // the jump at a group boundary: the most frames together, in two groups
        SolveOptions o;
        o.first_shot = opt.first_shot;
        o.lines = *std::min_element(opt.lines.begin(), opt.lines.end());
        o.transfer = opt.transfers.front();
        result.group_jump = group_jump(cl, ps_span, o);
    }
    std::string lines_from = "sphere";
    if (opt.lines_from == LineSource::Bundles) {
        const std::uint32_t side = bundle_side_of(base, scenes.front());
        lines_from = "bundles " + std::to_string(side) + "x" + std::to_string(side);
    }
    write_table(result, scene.name, lines_from, opt.output_dir);
    write_summary(result, scene.name, opt.output_dir);
    result.slope = write_study_figures(result, opt.transfers, opt.lines, together, scene.name,
                                       opt.output_dir);
    return result;
}

}  // namespace mflm
