// image_io.cpp — OpenImageIO output, written atomically; the format follows the file extension
// of the final name, which the temporary keeps (util/atomic_file.h).
#include "io/image_io.h"

#include <OpenImageIO/imageio.h>


#include "util/atomic_file.h"
#include "util/error.h"

namespace mflm {
namespace {

void write_any(const std::string& path, int w, int h, OIIO::TypeDesc type, const void* data) {
    write_atomically(path, "the image", [&](const std::string& tmp, std::string* why) {
        auto out = OIIO::ImageOutput::create(tmp);
        if (!out) {
            *why = "OpenImageIO cannot write this format";
            return false;
        }
        OIIO::ImageSpec spec(w, h, 3, type);
        if (!out->open(tmp, spec) || !out->write_image(type, data) || !out->close()) {
            *why = out->geterror();
            return false;
        }
        return true;
    });
}

}  // namespace

void write_png(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
    write_any(path, width, height, OIIO::TypeDesc::UINT8, rgb.data());
}

void write_exr(const std::string& path, int width, int height, const std::vector<float>& rgb) {
    write_any(path, width, height, OIIO::TypeDesc::FLOAT, rgb.data());
}

std::vector<float> read_image(const std::string& path, int* width, int* height) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw InputError(path + ": cannot read the image");
    const OIIO::ImageSpec& spec = in->spec();
    *width = spec.width;
    *height = spec.height;
    std::vector<float> all(std::size_t(spec.width) * std::size_t(spec.height) * std::size_t(spec.nchannels));
    if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, all.data()))
        throw InputError(path + ": cannot read the image (" + in->geterror() + ")");
    in->close();
    std::vector<float> rgb(std::size_t(spec.width) * std::size_t(spec.height) * 3);
    for (std::size_t i = 0; i < std::size_t(spec.width) * std::size_t(spec.height); ++i)
        for (int c = 0; c < 3; ++c)
            rgb[3 * i + std::size_t(c)] = all[i * std::size_t(spec.nchannels) + std::size_t(std::min(c, spec.nchannels - 1))];
    return rgb;
}

}  // namespace mflm
