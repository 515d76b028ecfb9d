// reference.cpp — the study's references, tried in order: answers beside the scene, a given file,
// the closed furnace, a converged solve.
#include "study/reference.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/solver.h"
#include "io/radani.h"
#include "pipeline/solve_job.h"
#include "util/bytes.h"
#include "util/error.h"
#include "util/progress.h"
#include "util/user_cache.h"

namespace mflm {
namespace {

namespace fs = std::filesystem;

std::string cache_dir() {
    const std::string d = user_cache_dir("mflm/references");
    return d.empty() ? "mflm-references" : d;
}

glm::dvec3 rgb_of(const nlohmann::json& r) {
    return {r.at(0).get<double>(), r.at(1).get<double>(), r.at(2).get<double>()};
}

// SCENE.answers.json: {"frames": [{"frame": F, "meshes": {NAME: {"radiosity": [r, g, b]}}}]}.
// A mesh that reflects nothing is exact by construction and is left out.
std::vector<MeshAnswer> read_answers(const fs::path& path, const PatchScene& ps) {
    std::vector<MeshAnswer> answers;
    try {
        std::ifstream in(path);
        const nlohmann::json doc = nlohmann::json::parse(in);
        for (const auto& fr : doc.at("frames")) {
            double brightest = 0.0;
            for (const auto& [name, m] : fr.at("meshes").items())
                brightest = std::max(brightest, glm::length(rgb_of(m.at("radiosity"))));
            for (const auto& [name, m] : fr.at("meshes").items()) {
                const MeshPatches* mp = nullptr;
                for (const auto& mm : ps.meshes)
                    if (mm.name == name) mp = &mm;
                if (!mp) throw InputError(path.string() + ": no mesh named " + name);
                bool reflects = false;
                for (std::uint32_t p = mp->first; p < mp->first + mp->count; ++p)
                    reflects = reflects || glm::any(glm::greaterThan(ps.reflectance[p], glm::vec3(0.0f)));
                const glm::dvec3 v = rgb_of(m.at("radiosity"));
                const double scale = glm::length(v) > 0.0 ? glm::length(v) : brightest;
                if (reflects && scale > 0.0)
                    answers.push_back({fr.at("frame").get<int>(), mp->first, mp->count, v, scale});
            }
        }
    } catch (const nlohmann::json::exception& e) {
        throw InputError(path.string() + ": " + e.what());
    }
    if (answers.empty()) throw InputError(path.string() + ": no usable answer");
    return answers;
}

std::vector<float> radiosity_from_file(const std::string& path, const PatchScene& ps) {
    const std::size_t P = ps.patch_count();
    const FrameRange& span = ps.frames;
    RadiosityAnimation r = read_radani(path);
    if (r.patches.size() != P || r.first_frame > span.first || r.last_frame < span.last)
        throw InputError(path + ": the reference does not cover this scene's " + std::to_string(P) +
                         " patches and frames " + std::to_string(span.first) + "-" +
                         std::to_string(span.last));
    return r.radiosity_of_frames(span.first - r.first_frame, span.count());
}

// A closed furnace: every patch emits the same E > 0 and reflects the same rho < 1 and no punctual
// light shines, so B = E / (1 - rho) everywhere -- when no line escapes, which a quick solve checks.
bool closed_furnace(const PatchScene& ps, ClContext& cl) {
    if (!ps.lights.empty() || ps.material_frames.rows() > 0) return false;
    for (std::size_t p = 0; p < ps.patch_count(); ++p)
        if (ps.emission[p] != ps.emission[0] || ps.reflectance[p] != ps.reflectance[0]) return false;
    if (!glm::all(glm::greaterThan(ps.emission[0], glm::vec3(0.0f))) ||
        !glm::all(glm::lessThan(ps.reflectance[0], glm::vec3(1.0f))))
        return false;
    SolveOptions probe;
    probe.lines = 20000;
    probe.first_shot = 0.0;
    return solve(cl, ps, probe).counts.lost_sends == 0;
}

std::vector<float> furnace_radiosity(const PatchScene& ps) {
    const std::size_t P = ps.patch_count();
    std::vector<float> ref(std::size_t(ps.frames.count()) * P * 3);
    for (std::size_t i = 0; i < ref.size(); ++i) {
        const std::size_t p = (i / 3) % P;
        const int c = int(i % 3);
        ref[i] = ps.emission[p][c] / (1.0f - ps.reflectance[p][c]);
    }
    return ref;
}

// A solve with ref_lines lines, read from the cache when an earlier study made it.
std::vector<float> converged_radiosity(const StudyOptions& opt, const Scene& scene,
                                       const PatchScene& ps, ClContext& cl,
                                       std::uint64_t ref_lines) {
    // the estimator's revision: a reference cached by an earlier one is solved again
    // (2: the first shot's cluster rule, the chain end's completion, contact refinement;
    // 3: punctual lights; 4: animated materials, skins and morph weights read; 5: chain-end
    // receivers drawn frame by frame, deforming meshes; 6: chains independent -- each draws its
    // own chain-end receivers -- and a chain's radiosity rounded to float before it is pooled)
    constexpr int kEstimatorRevision = 6;
    const std::uint64_t which = fnv1a(reinterpret_cast<const unsigned char*>(opt.scene_choice.data()),
                                      opt.scene_choice.size(), scene.content_hash);
    char name[192];
    std::snprintf(name, sizeof name, "%016llx_f%d-%d_p%g_l%llu_s%g_e%d.radani",
                  static_cast<unsigned long long>(which), ps.frames.first, ps.frames.last,
                  double(ps.patch_size), static_cast<unsigned long long>(ref_lines), opt.first_shot,
                  kEstimatorRevision);
    const std::string cached = cache_dir() + "/" + name;
    if (fs::exists(cached)) {
        try {
            RadiosityAnimation r = read_radani(cached);
            if (r.patches.size() == ps.patch_count() && r.frame_count() == ps.frames.count())
                return r.radiosity_of_frames(0, r.frame_count());
        } catch (const InputError&) {
            // a damaged cache entry is solved again
        }
    }
    if (!opt.quiet)
        std::fprintf(stderr, "study: solving the reference with %llu lines (cached in %s)\n",
                     static_cast<unsigned long long>(ref_lines), cached.c_str());
    SolveOptions ro;
    ro.first_shot = opt.first_shot;
    ro.lines = ref_lines;
    ro.seed = 0x5EEDC0DEull;
    Progress pr("reference");
    if (!opt.quiet) ro.progress = [&](double f) { pr.update(f); };
    Solution s = solve(cl, ps, ro);
    if (!opt.quiet) pr.finish();
    std::error_code ec;
    fs::create_directories(cache_dir(), ec);
    try {
        write_radani(make_radani(scene, ps, s, ro, ps.frames), cached);
    } catch (const EnvironmentError&) {
        // no cache: the study still runs
    }
    return std::move(s.radiosity);
}

}  // namespace

StudyReference study_reference(const StudyOptions& opt, const Scene& scene,
                               const PatchScene& ps_span, ClContext& cl) {
    StudyReference ref;
    const fs::path answers_path = fs::path(opt.scene_path).replace_extension(".answers.json");
    if (opt.reference == "auto" && fs::exists(answers_path)) {
        ref.answers = read_answers(answers_path, ps_span);
        ref.kind = "analytic: " + answers_path.filename().string();
    } else if (opt.reference != "auto") {
        ref.radiosity = radiosity_from_file(opt.reference, ps_span);
        ref.kind = "file " + opt.reference;
    } else if (closed_furnace(ps_span, cl)) {
        ref.radiosity = furnace_radiosity(ps_span);
        ref.kind = "analytic: closed furnace, B = E / (1 - rho)";
    } else {
        const std::uint64_t max_lines = *std::max_element(opt.lines.begin(), opt.lines.end());
        const std::uint64_t ref_lines = std::max<std::uint64_t>(16 * max_lines, 4000000);
        ref.radiosity = converged_radiosity(opt, scene, ps_span, cl, ref_lines);
        ref.kind = "converged, " + std::to_string(ref_lines) + " lines";
    }
    return ref;
}

}  // namespace mflm
