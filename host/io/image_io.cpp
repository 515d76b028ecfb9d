// image_io.cpp — images through the image module (io/image_module.h), written atomically; the
// format follows the file extension of the final name, which the temporary keeps
// (util/atomic_file.h).
#include "io/image_io.h"

#include "io/image_module.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace mflm {
namespace {

void write_any(const std::string& path, int w, int h, bool is_float, const void* data) {
    const ImageModuleApi& images = image_module();
    write_atomically(path, "the image", [&](const std::string& tmp, std::string* why) {
        return images.write_rgb(tmp.c_str(), w, h, is_float, data, why);
    });
}

}  // namespace

void write_png(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb) {
    write_any(path, width, height, false, rgb.data());
}

void write_exr(const std::string& path, int width, int height, const std::vector<float>& rgb) {
    write_any(path, width, height, true, rgb.data());
}

std::vector<float> read_image(const std::string& path, int* width, int* height) {
    std::vector<float> rgb;
    std::string why;
    if (!image_module().read_rgb(path.c_str(), &rgb, width, height, &why))
        throw InputError(path + ": cannot read the image (" + why + ")");
    return rgb;
}

}  // namespace mflm
