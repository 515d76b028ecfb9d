// study.cpp — the sweeps of `mflm study`. Every run solves frames first .. first + k - 1 together
// (k = 1 is the independent baseline); errors are measured on every solved frame against the
// reference of that frame.
#include "study/study.h"


#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cl/cl_context.h"
#include "engine/patch_scene.h"
#include "engine/solver.h"
#include "io/binary_file.h"
#include "io/radani.h"
#include "pipeline/solve_job.h"
#include "scene/gltf_scene.h"
#include "study/error_measures.h"
#include "study/plot.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/parse.h"
#include "util/progress.h"

namespace mflm {
namespace {

namespace fs = std::filesystem;

double peak_mib() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;
}

std::string cache_dir() {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/mflm/references";
    if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/mflm/references";
    return "mflm-references";
}

// A closed furnace: every patch emits the same E > 0 and reflects the same rho < 1, so B = E /
// (1 - rho) everywhere -- when no line escapes, which the caller checks.
bool uniform_furnace(const PatchScene& ps) {
    for (std::size_t p = 0; p < ps.patch_count(); ++p)
        if (ps.emission[p] != ps.emission[0] || ps.reflectance[p] != ps.reflectance[0]) return false;
    return glm::all(glm::greaterThan(ps.emission[0], glm::vec3(0.0f))) &&
           glm::all(glm::lessThan(ps.reflectance[0], glm::vec3(1.0f)));
}

}  // namespace

std::vector<std::uint64_t> parse_count_list(const std::string& text, const std::string& option) {
    std::vector<std::uint64_t> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(parse_count(item, option));
    if (out.empty()) throw UsageError(option + " needs at least one value");
    return out;
}

std::vector<int> parse_int_list(const std::string& text, const std::string& option) {
    std::vector<int> out;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        const std::uint64_t v = parse_count(item, option);
        if (v > 100000) throw UsageError(option + " '" + item + "' is too large");
        out.push_back(int(v));
    }
    if (out.empty()) throw UsageError(option + " needs at least one value");
    return out;
}

StudyResult run_study(const StudyOptions& opt) {
    if (opt.seeds < 1) throw UsageError("--seeds must be at least 1");
    std::error_code ec;
    fs::create_directories(opt.output_dir, ec);
    if (!fs::is_directory(opt.output_dir))
        throw EnvironmentError("-o " + opt.output_dir + ": cannot create the output directory");
    Scene scene = load_gltf_scene(opt.scene_path, nullptr, opt.scene_choice);
    FrameRange all = select_frames(scene, opt.first_frame, std::nullopt, opt.fps);
    // frames together: by default at most the scene's frames (a still scene has one)
    std::vector<int> together = opt.frames_together;
    if (together.empty()) {
        for (int k : {1, 2, 4, 8, 16, 32, 60}) {
            const int capped = std::min(k, all.count());
            if (std::find(together.begin(), together.end(), capped) == together.end())
                together.push_back(capped);
        }
        if (together.back() < 60 && !opt.quiet)
            std::fprintf(stderr, "study: the scene has %d frame%s from frame %d; frames together "
                         "up to %d\n", all.count(), all.count() == 1 ? "" : "s", all.first,
                         all.count());
    }
    const int kmax_req = *std::max_element(together.begin(), together.end());
    FrameRange span = all;
    span.last = span.first + kmax_req - 1;
    PatchScene ps_span = prepare_patch_scene(scene, span, opt.patch_size);
    const std::size_t P = ps_span.patch_count();
    ClContext cl(opt.device);
    StudyResult result;

    // the reference of every frame of the span
    std::vector<float> ref(std::size_t(span.count()) * P * 3);
    SolveOptions so;
    so.first_shot = opt.first_shot;
    // analytic answers shipped beside the scene (SCENE.answers.json): mesh means per frame
    struct Answer {
        int frame;
        std::uint32_t first, count;  // the mesh's patches
        glm::dvec3 radiosity;
        double scale;  // what the error is relative to: |radiosity|, or for a black answer (a
                       // shadowed receiver) the frame's brightest answer
    };
    std::vector<Answer> answers;
    const fs::path answers_path = fs::path(opt.scene_path).replace_extension(".answers.json");
    if (opt.reference == "auto" && fs::exists(answers_path)) {
        nlohmann::json doc;
        try {
            std::ifstream in(answers_path);
            doc = nlohmann::json::parse(in);
            for (const auto& fr : doc.at("frames")) {
                double brightest = 0.0;
                for (const auto& [name, m] : fr.at("meshes").items()) {
                    const auto& r = m.at("radiosity");
                    brightest = std::max(brightest, glm::length(glm::dvec3(
                        r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>())));
                }
                for (const auto& [name, m] : fr.at("meshes").items()) {
                    const MeshPatches* mp = nullptr;
                    for (const auto& mm : ps_span.meshes)
                        if (mm.name == name) mp = &mm;
                    if (!mp) throw InputError(answers_path.string() + ": no mesh named " + name);
                    bool reflects = false;  // a mesh that reflects nothing is exact by construction
                    for (std::uint32_t p = mp->first; p < mp->first + mp->count; ++p)
                        reflects = reflects || glm::any(glm::greaterThan(ps_span.reflectance[p], glm::vec3(0.0f)));
                    const auto& r = m.at("radiosity");
                    const glm::dvec3 v(r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>());
                    const double scale = glm::length(v) > 0.0 ? glm::length(v) : brightest;
                    if (reflects && scale > 0.0)
                        answers.push_back({fr.at("frame").get<int>(), mp->first, mp->count, v, scale});
                }
            }
        } catch (const nlohmann::json::exception& e) {
            throw InputError(answers_path.string() + ": " + e.what());
        }
        if (answers.empty()) throw InputError(answers_path.string() + ": no usable answer");
        result.reference_kind = "analytic: " + answers_path.filename().string();
    }
    if (!answers.empty()) {
        // nothing more to solve
    } else if (opt.reference != "auto") {
        Radani r = read_radani(opt.reference);
        if (r.patches.size() != P || r.first_frame > span.first || r.last_frame < span.last)
            throw InputError(opt.reference + ": the reference does not cover this scene's " +
                             std::to_string(P) + " patches and frames " +
                             std::to_string(span.first) + "-" + std::to_string(span.last));
        std::copy(r.radiosity.begin() + std::ptrdiff_t(std::size_t(span.first - r.first_frame) * P * 3),
                  r.radiosity.begin() + std::ptrdiff_t(std::size_t(span.last - r.first_frame + 1) * P * 3),
                  ref.begin());
        result.reference_kind = "file " + opt.reference;
    } else {
        bool analytic = false;
        if (uniform_furnace(ps_span)) {
            SolveOptions probe;
            probe.lines = 20000;
            probe.first_shot = 0.0;
            Solution s = solve(cl, ps_span, probe);
            analytic = s.counts.lost_sends == 0;
        }
        if (analytic) {
            for (std::size_t i = 0; i < ref.size(); ++i) {
                const std::size_t p = (i / 3) % P;
                const int c = int(i % 3);
                ref[i] = ps_span.emission[p][c] / (1.0f - ps_span.reflectance[p][c]);
            }
            result.reference_kind = "analytic: closed furnace, B = E / (1 - rho)";
        } else {
            const std::uint64_t max_lines = *std::max_element(opt.lines.begin(), opt.lines.end());
            const std::uint64_t ref_lines = std::max<std::uint64_t>(16 * max_lines, 4000000);
            // the estimator's revision: a reference cached by an earlier one is solved again
            // (2: the first shot's cluster rule, the chain end's completion, contact refinement)
            constexpr int kEstimatorRevision = 2;
            const std::uint64_t which = fnv1a(
                reinterpret_cast<const unsigned char*>(opt.scene_choice.data()),
                opt.scene_choice.size(), scene.content_hash);
            char name[192];
            std::snprintf(name, sizeof name, "%016llx_f%d-%d_p%g_l%llu_s%g_e%d.radani",
                          static_cast<unsigned long long>(which), span.first, span.last,
                          double(ps_span.patch_size), static_cast<unsigned long long>(ref_lines),
                          opt.first_shot, kEstimatorRevision);
            const std::string cached = cache_dir() + "/" + name;
            bool loaded = false;
            if (fs::exists(cached)) {
                try {
                    Radani r = read_radani(cached);
                    if (r.patches.size() == P && r.radiosity.size() == ref.size()) {
                        ref = r.radiosity;
                        loaded = true;
                    }
                } catch (const InputError&) {
                    loaded = false;  // a damaged cache entry is solved again
                }
            }
            if (!loaded) {
                if (!opt.quiet)
                    std::fprintf(stderr, "study: solving the reference with %llu lines (cached in %s)\n",
                                 static_cast<unsigned long long>(ref_lines), cached.c_str());
                SolveOptions ro = so;
                ro.lines = ref_lines;
                ro.seed = 0x5EEDC0DEull;
                Progress pr("reference");
                if (!opt.quiet) ro.progress = [&](double f) { pr.update(f); };
                Solution s = solve(cl, ps_span, ro);
                if (!opt.quiet) pr.finish();
                ref = s.radiosity;
                fs::create_directories(cache_dir(), ec);
                try {
                    write_radani(make_radani(scene, ps_span, s, false), cached);
                } catch (const EnvironmentError&) {
                    // no cache: the study still runs
                }
            }
            result.reference_kind = "converged, " + std::to_string(ref_lines) + " lines";
        }
    }

    // the sweep
    for (const auto& t : opt.transfers)
        if (t != "multipath" && t != "jacobi")
            throw UsageError("--transfers '" + t + "': use multipath and/or jacobi");
    std::size_t total = opt.transfers.size() * together.size() * opt.lines.size() *
                        std::size_t(opt.seeds),
                done = 0;
    Progress pr("study");
    // Seeds outermost: the machine's speed drifts over minutes, so each round of seeds meets the
    // drift at every point alike, and a point's best time over the seeds does not depend on
    // when in the sweep it ran.
    std::vector<PatchScene> scenes;
    for (int k : together) {
        FrameRange fr = all;
        fr.last = fr.first + k - 1;
        scenes.push_back(prepare_patch_scene(scene, fr, opt.patch_size));
    }
    for (int s = 0; s < opt.seeds; ++s)
    for (const auto& transfer : opt.transfers)
    for (std::size_t ki = 0; ki < together.size(); ++ki) {
        const int k = together[ki];
        FrameRange fr = all;
        fr.last = fr.first + k - 1;
        const PatchScene& ps = scenes[ki];
        for (std::uint64_t lines : opt.lines) {
                SolveOptions o = so;
                o.lines = lines;
                o.seed = std::uint64_t(s) + 1;
                o.transfer = transfer == "jacobi" ? TransferRule::Jacobi : TransferRule::MultiPath;
                o.lines_from = opt.lines_from;
                o.bundle_side = opt.bundle_side;
                auto t0 = std::chrono::steady_clock::now();
                Solution sol = solve(cl, ps, o);
                StudyRow row;
                row.rule = transfer;
                row.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                row.lines = lines;
                row.frames_together = k;
                row.seed = o.seed;
                row.per_frame = row.wall / k;
                row.first_shot = sol.times.first_shot;
                row.intersect = sol.times.intersect;
                row.merge = sol.times.merge;
                row.transfer = sol.times.transfer;
                row.peak_mib = peak_mib();
                row.counters_mib = double(sol.counter_bytes) / 1048576.0;
                double sum2 = 0.0, flick = 0.0;
                int nflick = 0;
                if (!answers.empty()) {
                    // mesh means against the answers of the frames this run solved
                    int n = 0;
                    for (const auto& a : answers) {
                        const int f = a.frame - fr.first;
                        if (f < 0 || f >= k) continue;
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
                    result.rows.push_back(row);
                    if (!opt.quiet) pr.update(double(++done) / double(total));
                    continue;
                }
                for (int f = 0; f < k; ++f) {
                    const float* b = sol.radiosity.data() + std::size_t(f) * P * 3;
                    const float* r = ref.data() + std::size_t(f) * P * 3;
                    FrameError e = frame_error(b, r, ps.area);
                    sum2 += e.rms * e.rms;
                    row.worst = std::max(row.worst, e.worst);
                    if (f > 0) {
                        double fl = flicker(b - P * 3, b, r - P * 3, r, ps.area);
                        if (fl >= 0) {
                            flick += fl;
                            ++nflick;
                        }
                    }
                }
                row.rms = std::sqrt(sum2 / k);
                row.flicker = nflick > 0 ? flick / nflick : -1.0;
                result.rows.push_back(row);
                if (!opt.quiet) pr.update(double(++done) / double(total));
            }
    }
    if (!opt.quiet) pr.finish();

    // the jump at a group boundary: the most frames together, again in two groups
    if (kmax_req >= 2) {
        FrameRange fr = all;
        fr.last = fr.first + kmax_req - 1;
        PatchScene ps = prepare_patch_scene(scene, fr, opt.patch_size);
        SolveOptions o = so;
        o.lines = *std::min_element(opt.lines.begin(), opt.lines.end());
        o.transfer = opt.transfers.front() == "jacobi" ? TransferRule::Jacobi : TransferRule::MultiPath;
        Solution one = solve(cl, ps, o);
        o.group = (kmax_req + 1) / 2;
        Solution two = solve(cl, ps, o);
        double worst = 0.0;
        for (std::size_t i = 0; i < one.radiosity.size(); ++i) {
            const double a = one.radiosity[i], b = two.radiosity[i];
            worst = std::max(worst, std::fabs(a - b) / std::max(1e-9, std::max(std::fabs(a), std::fabs(b))));
        }
        result.group_jump = worst;
    }

    // the CSV (bundles: with the side used)
    std::string lines_from = "sphere";
    if (opt.lines_from == LineSource::Bundles) {
        SolveOptions so_side;
        so_side.bundle_side = opt.bundle_side;
        const std::uint32_t side = bundle_side_of(so_side, scenes.front());
        lines_from = "bundles " + std::to_string(side) + "x" + std::to_string(side);
    }
    const std::string csv = (fs::path(opt.output_dir) / "study.csv").string();
    {
        std::ostringstream out;
        out << "scene,transfer,lines,frames_together,seed,wall_s,time_per_frame_s,first_shot_s,intersect_s,"
               "merge_s,transfer_s,peak_mib,counters_mib,rms_error,worst_error,flicker,reference,"
               "lines_from\n";
        for (const auto& r : result.rows)
            out << scene.name << "," << r.rule << "," << r.lines << "," << r.frames_together << "," << r.seed << ","
                << r.wall << "," << r.per_frame << "," << r.first_shot << "," << r.intersect << ","
                << r.merge << "," << r.transfer << "," << r.peak_mib << "," << r.counters_mib << ","
                << (r.rms >= 0 ? std::to_string(r.rms) : "") << "," << r.worst << "," << (r.flicker >= 0 ? std::to_string(r.flicker) : "")
                << ",\"" << result.reference_kind << "\","
                << lines_from << "\n";
        write_text_atomically(csv, "the study table", out.str());
    }
    {
        const std::string summary = (fs::path(opt.output_dir) / "summary.txt").string();
        std::ostringstream out;
        out << "scene " << scene.name << "\nreference " << result.reference_kind << "\n";
        if (result.group_jump >= 0.0)
            out << "group_jump " << result.group_jump
                << "  (max relative change of B when the most frames together are solved in two "
                   "groups)\n";
        else
            out << "group_jump n/a  (one frame at most together: no group boundary)\n";
        write_text_atomically(summary, "the study summary", out.str());
    }

    // figures: means over seeds
    std::string plot_transfer = opt.transfers.front();  // the figures' transfer unless said
    auto mean_of = [&](int k, std::uint64_t lines, double StudyRow::*field) {
        double s = 0;
        int n = 0;
        for (const auto& r : result.rows)
            if (r.frames_together == k && r.lines == lines && r.rule == plot_transfer) {
                s += r.*field;
                ++n;
            }
        return n ? s / n : 0.0;
    };
    auto rms_of = [&](int k, std::uint64_t lines) {  // root mean square over seeds
        double s = 0;
        int n = 0;
        for (const auto& r : result.rows)
            if (r.frames_together == k && r.lines == lines && r.rule == plot_transfer && r.rms >= 0) {
                s += r.rms * r.rms;
                ++n;
            }
        return n ? std::sqrt(s / n) : 0.0;
    };
    const float palette[6][3] = {{0.85f, 0.2f, 0.15f}, {0.15f, 0.4f, 0.85f}, {0.1f, 0.6f, 0.2f},
                                 {0.6f, 0.3f, 0.7f}, {0.9f, 0.6f, 0.1f}, {0.3f, 0.3f, 0.3f}};
    const int kmax = *std::max_element(together.begin(), together.end());
    const int kmin = *std::min_element(together.begin(), together.end());
    // error of the fewest and the most frames solved together, for every line count, against x
    auto error_series = [&](Plot& p, auto x_of, auto name_of) {
        int ci = 0;
        for (int k : {kmin, kmax}) {
            PlotSeries s;
            for (auto l : opt.lines) {
                s.x.push_back(x_of(k, l));
                s.y.push_back(rms_of(k, l));
            }
            s.name = name_of(k, s);
            std::copy(palette[ci], palette[ci] + 3, s.rgb);
            ++ci;
            p.series.push_back(s);
            if (kmin == kmax) break;
        }
    };
    {
        Plot p;
        p.title = scene.name + ": error against lines";
        p.x_label = "lines";
        p.y_label = "relative RMS error";
        p.log_x = p.log_y = true;
        error_series(
            p, [](int, std::uint64_t l) { return double(l); },
            [&](int k, const PlotSeries& s) {
                const double slope = log_log_slope(s.x, s.y);
                if (k == kmax) result.slope = slope;
                char name[64];
                std::snprintf(name, sizeof name, "%d frame%s, slope %.2f", k, k == 1 ? "" : "s", slope);
                return std::string(name);
            });
        write_plot_png(p, (fs::path(opt.output_dir) / "error_vs_lines.png").string());
    }
    {
        Plot p;
        p.title = scene.name + ": time per frame against frames solved together";
        p.x_label = "frames solved together";
        p.y_label = "seconds per frame";
        p.log_x = true;
        int ci = 0;
        for (auto l : opt.lines) {
            PlotSeries s;
            for (int k : together) {
                s.x.push_back(k);
                s.y.push_back(mean_of(k, l, &StudyRow::per_frame));
            }
            s.name = std::to_string(l) + " lines";
            std::copy(palette[ci % 6], palette[ci % 6] + 3, s.rgb);
            ++ci;
            p.series.push_back(s);
        }
        write_plot_png(p, (fs::path(opt.output_dir) / "time_per_frame.png").string());
    }
    {
        Plot p;
        p.title = scene.name + ": error against time per frame";
        p.x_label = "seconds per frame";
        p.y_label = "relative RMS error";
        p.log_x = p.log_y = true;
        error_series(
            p, [&](int k, std::uint64_t l) { return mean_of(k, l, &StudyRow::per_frame); },
            [&](int k, const PlotSeries&) {
                return (k == 1 ? std::string("independent") : std::to_string(k) + " frames together") +
                       (opt.transfers.size() > 1 ? ", " + plot_transfer : std::string());
            });
        // the other transfer rules, at the most frames together, dashed: equal-time comparison
        for (std::size_t t = 1; t < opt.transfers.size(); ++t) {
            plot_transfer = opt.transfers[t];
            PlotSeries s;
            for (auto l : opt.lines) {
                s.x.push_back(mean_of(kmax, l, &StudyRow::per_frame));
                s.y.push_back(rms_of(kmax, l));
            }
            s.name = std::to_string(kmax) + " frames together, " + plot_transfer;
            s.rgb[0] = 0.1f;
            s.rgb[1] = 0.6f;
            s.rgb[2] = 0.2f;
            p.series.push_back(s);
        }
        plot_transfer = opt.transfers.front();
        write_plot_png(p, (fs::path(opt.output_dir) / "error_vs_time.png").string());
    }
    return result;
}

}  // namespace mflm
