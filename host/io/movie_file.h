// movie_file.h — an H.264 MP4 written frame by frame through the image module's encoder, whole
// or not at all: the caller gives a temporary path (util/atomic_file.h moves it into place).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace mflm {

class MovieFile {
public:
    // Writes `path` (a temporary); errors are EnvironmentErrors naming `name` (the movie's final
    // name, which the user knows).
    MovieFile(const std::string& path, const std::string& name, int width, int height, double fps, int crf);
    ~MovieFile();  // an unfinished movie is abandoned
    MovieFile(const MovieFile&) = delete;
    MovieFile& operator=(const MovieFile&) = delete;

    void add(const std::vector<std::uint8_t>& rgb);  // 8-bit sRGB, width x height, top row first
    void finish();                                   // the trailer written and the file closed

private:
    std::string name_;
    void* movie_ = nullptr;
    std::size_t frame_bytes_ = 0;
};

}  // namespace mflm
