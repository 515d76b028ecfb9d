// error_measures.cpp — error, flicker and the fitted convergence slope.
#include "study/error_measures.h"

#include <algorithm>
#include <cmath>

namespace mflm {

FrameError frame_error(const float* b, const float* ref, const std::vector<float>& area) {
    FrameError e;
    double num = 0.0, den = 0.0, mean = 0.0, total = 0.0;
    for (std::size_t p = 0; p < area.size(); ++p) {
        double r = 0.0;
        for (int c = 0; c < 3; ++c) r += std::fabs(double(ref[3 * p + std::size_t(c)]));
        mean += double(area[p]) * r;
        total += double(area[p]);
    }
    mean = total > 0 ? mean / total : 0.0;
    for (std::size_t p = 0; p < area.size(); ++p) {
        double d2 = 0.0, r2 = 0.0, dn = 0.0, rn = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double d = double(b[3 * p + std::size_t(c)]) - double(ref[3 * p + std::size_t(c)]);
            const double r = double(ref[3 * p + std::size_t(c)]);
            d2 += d * d;
            r2 += r * r;
            dn += std::fabs(d);
            rn += std::fabs(r);
        }
        num += double(area[p]) * d2;
        den += double(area[p]) * r2;
        if (rn > 0.01 * mean) e.worst = std::max(e.worst, dn / rn);
    }
    e.rms = den > 0 ? std::sqrt(num / den) : 0.0;
    return e;
}

double flicker(const float* b0, const float* b1, const float* r0, const float* r1,
               const std::vector<float>& area) {
    double num = 0.0, den = 0.0;
    for (std::size_t p = 0; p < area.size(); ++p) {
        double change = 0.0, level = 0.0, d2 = 0.0, r2 = 0.0;
        for (int c = 0; c < 3; ++c) {
            const std::size_t i = 3 * p + std::size_t(c);
            change += std::fabs(double(r1[i]) - double(r0[i]));
            level += std::fabs(double(r0[i]));
            const double de = (double(b1[i]) - double(r1[i])) - (double(b0[i]) - double(r0[i]));
            d2 += de * de;
            r2 += double(r0[i]) * double(r0[i]);
        }
        if (level <= 0.0 || change > 1e-3 * level) continue;
        num += double(area[p]) * d2;
        den += double(area[p]) * r2;
    }
    return den > 0 ? std::sqrt(num / den) : -1.0;
}

double log_log_slope(const std::vector<double>& x, const std::vector<double>& y) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
        if (!(x[i] > 0) || !(y[i] > 0)) continue;
        const double lx = std::log(x[i]), ly = std::log(y[i]);
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
        ++n;
    }
    const double den = n * sxx - sx * sx;
    return n >= 2 && den != 0 ? (n * sxy - sx * sy) / den : 0.0;
}

}  // namespace mflm
