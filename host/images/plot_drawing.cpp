// plot_drawing.cpp — a study's chart drawn with OpenImageIO (in the image module): axes with
// "nice" ticks (1-2-5 steps, or decades on log axes), series as polylines with point marks, a
// legend; text with the DejaVu font OpenImageIO finds.
#include "images/plot_drawing.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>


namespace mflm {
namespace {

using OIIO::ImageBuf;
namespace IBA = OIIO::ImageBufAlgo;

std::string fmt(double v) {
    char b[32];
    const double a = std::fabs(v);
    if (v == 0.0) return "0";
    if (a >= 1e4 || a < 1e-3) {
        const int e = int(std::floor(std::log10(a) + 1e-9));
        const double m = v / std::pow(10.0, e);
        if (std::fabs(m - std::round(m)) < 1e-6) std::snprintf(b, sizeof b, "%de%d", int(std::round(m)), e);
        else std::snprintf(b, sizeof b, "%.1fe%d", m, e);
    }
    else if (a >= 100) std::snprintf(b, sizeof b, "%.0f", v);
    else std::snprintf(b, sizeof b, "%.3g", v);
    return b;
}

// ticks covering [lo, hi] (in axis units: log10 values on a log axis)
std::vector<double> ticks(double lo, double hi, bool log_axis) {
    std::vector<double> t;
    if (log_axis) {
        for (double d = std::ceil(lo - 1e-9); d <= hi + 1e-9; d += 1.0) t.push_back(d);
        if (t.size() < 2)  // less than a decade: 1-2-5 steps inside it
            for (double d = std::floor(lo); d <= hi; d += 1.0)
                for (double m : {2.0, 3.0, 5.0}) {
                    double v = d + std::log10(m);
                    if (v >= lo && v <= hi) t.push_back(v);
                }
        std::sort(t.begin(), t.end());
        return t;
    }
    const double span = hi - lo;
    double step = std::pow(10.0, std::floor(std::log10(span / 5.0)));
    for (double m : {1.0, 2.0, 5.0, 10.0})
        if (span / (step * m) <= 7.0) {
            step *= m;
            break;
        }
    for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * span; v += step) t.push_back(v);
    return t;
}

}  // namespace

bool draw_plot(const Plot& plot, const char* path, int width, int height, std::string* why) {
    ImageBuf img(OIIO::ImageSpec(width, height, 3, OIIO::TypeDesc::UINT8));
    const float white[3] = {1, 1, 1}, black[3] = {0, 0, 0}, grey[3] = {0.85f, 0.85f, 0.85f};
    IBA::fill(img, white);
    const int left = 90, right = width - 20, top = 50, bottom = height - 70;
    auto tx = [&](double v) { return plot.log_x ? std::log10(v) : v; };
    auto ty = [&](double v) { return plot.log_y ? std::log10(v) : v; };
    double x0 = DBL_MAX, x1 = -DBL_MAX, y0 = DBL_MAX, y1 = -DBL_MAX;
    for (const auto& s : plot.series)
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if ((plot.log_x && !(s.x[i] > 0)) || (plot.log_y && !(s.y[i] > 0))) continue;
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
            x0 = std::min(x0, tx(s.x[i]));
            x1 = std::max(x1, tx(s.x[i]));
            y0 = std::min(y0, ty(s.y[i]));
            y1 = std::max(y1, ty(s.y[i]));
        }
    if (x0 > x1) { x0 = 0; x1 = 1; y0 = 0; y1 = 1; }
    auto pad = [](double& a, double& b, bool log_axis) {
        double span = b - a;
        if (span <= 0) span = log_axis ? 1.0 : std::max(1.0, std::fabs(a));
        a -= 0.05 * span;
        b += 0.05 * span;
    };
    pad(x0, x1, plot.log_x);
    pad(y0, y1, plot.log_y);
    if (!plot.log_y && y0 > 0 && y0 < 0.3 * (y1 - y0)) y0 = 0;  // start linear axes at zero when near
    auto px = [&](double v) { return int(std::lround(left + (v - x0) / (x1 - x0) * (right - left))); };
    auto py = [&](double v) { return int(std::lround(bottom - (v - y0) / (y1 - y0) * (bottom - top))); };
    const char* font = "DejaVuSans";
    for (double t : ticks(x0, x1, plot.log_x)) {
        IBA::render_line(img, px(t), top, px(t), bottom, grey);
        IBA::render_text(img, px(t), bottom + 20, fmt(plot.log_x ? std::pow(10.0, t) : t), 14, font,
                         black, IBA::TextAlignX::Center);
    }
    for (double t : ticks(y0, y1, plot.log_y)) {
        IBA::render_line(img, left, py(t), right, py(t), grey);
        IBA::render_text(img, left - 8, py(t) + 5, fmt(plot.log_y ? std::pow(10.0, t) : t), 14, font,
                         black, IBA::TextAlignX::Right);
    }
    IBA::render_box(img, left, top, right, bottom, black);
    IBA::render_text(img, width / 2, 22, plot.title, 18, font, black, IBA::TextAlignX::Center);
    IBA::render_text(img, (left + right) / 2, height - 25, plot.x_label, 15, font, black,
                     IBA::TextAlignX::Center);
    IBA::render_text(img, 10, top - 6, plot.y_label, 15, font, black);
    int legend_y = top + 20;
    for (const auto& s : plot.series) {
        const float* c = s.rgb;
        int last_x = 0, last_y = 0, seg = 0;
        bool have = false;
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if ((plot.log_x && !(s.x[i] > 0)) || (plot.log_y && !(s.y[i] > 0))) continue;
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
            const int X = px(tx(s.x[i])), Y = py(ty(s.y[i]));
            if (have && (!s.dashed || (seg++ % 2 == 0)))
                for (int d = -1; d <= 1; ++d) IBA::render_line(img, last_x, last_y + d, X, Y + d, {c, 3});
            if (!s.dashed) IBA::render_box(img, X - 3, Y - 3, X + 3, Y + 3, {c, 3}, true);
            last_x = X;
            last_y = Y;
            have = true;
        }
        IBA::render_box(img, right - 270, legend_y - 8, right - 250, legend_y - 2, {c, 3}, true);
        IBA::render_text(img, right - 242, legend_y, s.name, 14, font, black);
        legend_y += 20;
    }
    if (img.write(path)) return true;
    *why = img.geterror();
    return false;
}

}  // namespace mflm
