// movie_encoder_ffmpeg.h — the image module's H.264 movie encoder (FFmpeg's libavcodec,
// libavformat, libswscale); its calls never throw.
#pragma once
#include <cstdint>
#include <string>

namespace mflm {

void* movie_open(const char* path, int width, int height, double fps, int crf, std::string* why);
bool movie_frame(void* movie, const std::uint8_t* rgb, std::string* why);
bool movie_close(void* movie, bool finish, std::string* why);

}  // namespace mflm
