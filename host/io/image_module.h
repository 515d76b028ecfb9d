// image_module.h — the image library as a module loaded on first use: OpenImageIO and the
// hundreds of libraries it pulls in (OpenCV, FFmpeg, GDAL...) cost half a second of start-up,
// so only the commands that read or write images pay it (libmflm_images.so, host/images/). The
// movie encoder (FFmpeg's libraries) lives there too, for the same reason.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace mflm {

struct Plot;

// What the module offers; each call returns false with `why` set instead of throwing (the
// module's exceptions never cross into the engine).
struct ImageModuleApi {
    int version;
    // rgb, row-major from the top-left, 8-bit (is_float false) or linear float, written to `path`
    // in the format its extension names
    bool (*write_rgb)(const char* path, int width, int height, bool is_float, const void* rgb, std::string* why);
    // any image as linear float rgb
    bool (*read_rgb)(const char* path, std::vector<float>* rgb, int* width, int* height, std::string* why);
    // a line chart drawn and written to `path` (study/plot.h)
    bool (*write_plot)(const Plot& plot, const char* path, int width, int height, std::string* why);
    // an H.264 movie (MP4, yuv420p) at `path`: opened with the frames' size, rate and x264's
    // constant rate factor (null with `why` set when it cannot be), fed 8-bit sRGB rgb frames in
    // order, then closed (which finishes the file; `finish` false abandons it, freeing all)
    void* (*movie_open)(const char* path, int width, int height, double fps, int crf, std::string* why);
    bool (*movie_frame)(void* movie, const std::uint8_t* rgb, std::string* why);
    bool (*movie_close)(void* movie, bool finish, std::string* why);
};
constexpr int kImageModuleVersion = 2;

// The module's entry point: extern "C" const ImageModuleApi* mflm_image_module_api();
#define MFLM_IMAGE_MODULE_ENTRY "mflm_image_module_api"
#define MFLM_IMAGE_MODULE_FILE "libmflm_images.so"

// The module, loaded once (thread-safe): from $MFLM_IMAGE_MODULE when set, else beside the
// executable, the folder above it, or the build folder. Throws EnvironmentError naming where it
// looked when none loads.
const ImageModuleApi& image_module();

}  // namespace mflm
