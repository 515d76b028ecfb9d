// plot.h — line charts drawn by mflm itself (OpenImageIO's ImageBuf: lines, boxes, text), for the
// study's figures: linear or logarithmic axes, several series with a legend.
#pragma once
#include <string>
#include <vector>

namespace mflm {

struct PlotSeries {
    std::string name;
    std::vector<double> x, y;
    float rgb[3] = {0.1f, 0.3f, 0.8f};
    bool dashed = false;  // drawn as a dashed line (a fitted model, say)
};

struct Plot {
    std::string title, x_label, y_label;
    bool log_x = false, log_y = false;
    std::vector<PlotSeries> series;
};

// Writes the chart as a PNG of width x height pixels; throws EnvironmentError when it cannot.
// Points that a log axis cannot show (<= 0) are left out.
void write_plot_png(const Plot& plot, const std::string& path, int width = 800, int height = 560);

}  // namespace mflm
