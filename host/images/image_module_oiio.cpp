// image_module_oiio.cpp — libmflm_images.so: the image module's calls (io/image_module.h) on
// OpenImageIO. Loaded by the engine on first use; nothing here throws past its entry points.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <exception>

#include "images/movie_encoder_ffmpeg.h"
#include "images/plot_drawing.h"
#include "io/image_module.h"

namespace mflm {
namespace {

bool write_rgb(const char* path, int w, int h, bool is_float, const void* rgb, std::string* why) try {
    const OIIO::TypeDesc type = is_float ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
    auto out = OIIO::ImageOutput::create(path);
    if (!out) {
        *why = "OpenImageIO cannot write this format";
        return false;
    }
    OIIO::ImageSpec spec(w, h, 3, type);
    if (!out->open(path, spec) || !out->write_image(type, rgb) || !out->close()) {
        *why = out->geterror();
        return false;
    }
    return true;
} catch (const std::exception& e) {
    *why = e.what();
    return false;
} catch (...) {
    *why = "an unknown error in OpenImageIO";
    return false;
}

bool read_rgb(const char* path, std::vector<float>* rgb, int* width, int* height, std::string* why) try {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        *why = OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    const std::size_t n = std::size_t(spec.width) * std::size_t(spec.height);
    const std::size_t ch = std::size_t(spec.nchannels);
    std::vector<float> all(n * ch);
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data())) {
        *why = in->geterror();
        return false;
    }
    in->close();
    *width = spec.width;
    *height = spec.height;
    rgb->assign(n * 3, 0.0f);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t c = 0; c < 3; ++c) (*rgb)[3 * i + c] = all[i * ch + std::min(c, ch - 1)];
    return true;
} catch (const std::exception& e) {
    *why = e.what();
    return false;
} catch (...) {
    *why = "an unknown error in OpenImageIO";
    return false;
}

bool write_plot(const Plot& plot, const char* path, int width, int height, std::string* why) try {
    return draw_plot(plot, path, width, height, why);
} catch (const std::exception& e) {
    *why = e.what();
    return false;
} catch (...) {
    *why = "an unknown error in OpenImageIO";
    return false;
}

const ImageModuleApi kApi = {kImageModuleVersion, write_rgb, read_rgb, write_plot,
                             movie_open, movie_frame, movie_close};

}  // namespace
}  // namespace mflm

extern "C" __attribute__((visibility("default"))) const mflm::ImageModuleApi* mflm_image_module_api() {
    return &mflm::kApi;
}
