// stats_json.cpp — the stats document, built with nlohmann::json.
#include "io/stats_json.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace mflm {

std::string stats_json(const RadiosityAnimation& r, bool patches) {
    using nlohmann::json;
    json doc;
    doc["lines"] = r.lines;
    doc["seed"] = r.seed;
    doc["patches"] = r.patches.size();
    doc["scene"] = r.scene_name;
    doc["fps"] = r.fps;
    if (!r.standard_error.empty()) doc["error_batches"] = r.error_batches;
    json frames = json::array();
    for (int f = 0; f < r.frame_count(); ++f) {
        json frame;
        frame["frame"] = r.first_frame + f;
        frame["time"] = double(r.first_frame + f) / double(r.fps);
        json meshes = json::object();
        for (const auto& m : r.meshes) {
            double area = 0.0, sum[3] = {0.0, 0.0, 0.0}, var[3] = {0.0, 0.0, 0.0};
            json per_patch = json::array(), per_patch_err = json::array();
            const bool have_err = !r.standard_error.empty();
            for (std::uint32_t p = m.first; p < m.first + m.count; ++p) {
                const float* b = r.frame_radiosity(f) + std::size_t(p) * 3;
                const double a = double(r.area_at(p, f));
                area += a;
                for (int c = 0; c < 3; ++c) sum[c] += a * double(b[c]);
                if (patches) per_patch.push_back({b[0], b[1], b[2]});
                if (have_err) {
                    const float* e = r.frame_standard_error(f) + std::size_t(p) * 3;
                    for (int c = 0; c < 3; ++c) var[c] += a * a * double(e[c]) * double(e[c]);
                    if (patches) per_patch_err.push_back({e[0], e[1], e[2]});
                }
            }
            json mj;
            mj["area"] = area;
            mj["patches"] = m.count;
            mj["radiosity"] = {area > 0 ? sum[0] / area : 0.0, area > 0 ? sum[1] / area : 0.0,
                               area > 0 ? sum[2] / area : 0.0};
            if (have_err && area > 0)  // patches' errors taken as independent
                mj["stderr"] = {std::sqrt(var[0]) / area, std::sqrt(var[1]) / area,
                                std::sqrt(var[2]) / area};
            if (patches) mj["patch_radiosity"] = std::move(per_patch);
            if (patches && have_err) mj["patch_stderr"] = std::move(per_patch_err);
            meshes[m.name] = std::move(mj);
        }
        frame["meshes"] = std::move(meshes);
        frames.push_back(std::move(frame));
    }
    doc["frames"] = std::move(frames);
    return doc.dump();
}

}  // namespace mflm
