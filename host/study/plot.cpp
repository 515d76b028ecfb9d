// plot.cpp — a study's chart written atomically; drawn by the image module (host/images/).
#include "study/plot.h"

#include "io/image_module.h"
#include "util/atomic_file.h"

namespace mflm {

void write_plot_png(const Plot& plot, const std::string& path, int width, int height) {
    const ImageModuleApi& images = image_module();
    write_atomically(path, "the plot", [&](const std::string& tmp, std::string* why) {
        return images.write_plot(plot, tmp.c_str(), width, height, why);
    });
}

}  // namespace mflm
