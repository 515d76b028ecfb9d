// image_io.cpp — OpenImageIO output; the format follows the file extension of the final name, so
// the temporary file keeps it ("frame_0001.tmp.PID.png").
#include "io/image_io.h"

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <unistd.h>

#include "util/error.h"

namespace mflm {
namespace {

void write_any(const std::string& path, int w, int h, OIIO::TypeDesc type, const void* data) {
    namespace fs = std::filesystem;
    fs::path target(path);
    fs::path tmp = target.parent_path() /
                   (target.stem().string() + ".tmp." + std::to_string(::getpid()) +
                    target.extension().string());
    auto out = OIIO::ImageOutput::create(tmp.string());
    if (!out) throw EnvironmentError(path + ": OpenImageIO cannot write this format");
    OIIO::ImageSpec spec(w, h, 3, type);
    if (!out->open(tmp.string(), spec) || !out->write_image(type, data) || !out->close()) {
        std::string why = out->geterror();
        std::error_code ec;
        fs::remove(tmp, ec);
        throw EnvironmentError(path + ": cannot write the image (" + why + ")");
    }
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw EnvironmentError(path + ": cannot move the finished image into place");
    }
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
