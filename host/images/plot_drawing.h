// plot_drawing.h — a study's chart drawn into a PNG by OpenImageIO (inside the image module).
#pragma once
#include <string>

#include "study/plot.h"

namespace mflm {

// Draws the chart and writes it to `path`; false with `why` set when it cannot be written.
bool draw_plot(const Plot& plot, const char* path, int width, int height, std::string* why);

}  // namespace mflm
