// image_io.h — frames written by OpenImageIO: 8-bit sRGB PNG or linear float EXR, atomically.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace mflm {

// rgb, row-major from the top-left. Writes `path` through a temporary file and a rename; throws
// EnvironmentError when it cannot.
void write_png(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb);
void write_exr(const std::string& path, int width, int height, const std::vector<float>& rgb);

// Reads an image as linear floats (for tests): rgb, with width and height.
std::vector<float> read_image(const std::string& path, int* width, int* height);

}  // namespace mflm
