// tone_map.cpp — exposure from the solution, filmic curve, sRGB.
#include "render/tone_map.h"

#include <algorithm>
#include <cmath>

namespace mflm {

float auto_exposure(const RadiosityAnimation& r, int first_index, int last_index) {
    const std::size_t P = r.patches.size();
    double sum = 0.0, weight = 0.0;
    for (int f = first_index; f <= last_index; ++f)
        for (std::size_t p = 0; p < P; ++p) {
            const AnimationPatch& pp = r.patches[p];
            if (pp.emission.x + pp.emission.y + pp.emission.z > 0.0f) continue;
            const float* b = r.frame_radiosity(f) + p * 3;
            const double lum = (0.2126 * double(b[0]) + 0.7152 * double(b[1]) + 0.0722 * double(b[2])) /
                               3.14159265358979;
            if (!std::isfinite(lum)) continue;  // (never averaged in: one would blacken every frame)
            // nothing reached it: the outer side of a closed room's double-sided wall, a face met
            // only from behind (Blender's Cornell box: exposure 378 with them, 6.2 without)
            if (!(lum > 0.0)) continue;
            const double a = double(r.area_at(p, f));
            sum += a * std::log(lum + 1e-6);
            weight += a;
        }
    if (!(weight > 0.0)) return 1.0f;
    const double log_avg = std::exp(sum / weight);
    return static_cast<float>(0.18 / std::max(log_avg, 1e-6));
}

float filmic(float x) {
    x = std::max(x, 0.0f);
    const float y = (x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f);
    return std::min(std::max(y, 0.0f), 1.0f);
}

void tone_map_srgb8(const std::vector<float>& radiance, float exposure,
                    std::vector<std::uint8_t>& out) {
    out.resize(radiance.size());
    for (std::size_t i = 0; i < radiance.size(); ++i) {
        const float v = filmic(radiance[i] * exposure);
        const float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
        out[i] = static_cast<std::uint8_t>(std::lround(std::min(std::max(s, 0.0f), 1.0f) * 255.0f));
    }
}

}  // namespace mflm
