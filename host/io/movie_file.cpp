// movie_file.cpp — the image module's movie calls (io/image_module.h) behind a class that throws.
#include "io/movie_file.h"

#include "io/image_module.h"
#include "util/error.h"

namespace mflm {

MovieFile::MovieFile(const std::string& path, const std::string& name, int width, int height, double fps, int crf)
    : name_(name), frame_bytes_(std::size_t(width) * std::size_t(height) * 3) {
    std::string why;
    movie_ = image_module().movie_open(path.c_str(), width, height, fps, crf, &why);
    if (!movie_) throw EnvironmentError(name_ + ": cannot start the movie (" + why + ")");
}

MovieFile::~MovieFile() {
    if (!movie_) return;
    std::string why;
    image_module().movie_close(movie_, false, &why);
}

void MovieFile::add(const std::vector<std::uint8_t>& rgb) {
    MFLM_CHECK(movie_ && rgb.size() == frame_bytes_, "a movie frame of the movie's size");
    std::string why;
    if (!image_module().movie_frame(movie_, rgb.data(), &why))
        throw EnvironmentError(name_ + ": cannot add a frame to the movie (" + why + ")");
}

void MovieFile::finish() {
    MFLM_CHECK(movie_, "an open movie");
    void* movie = movie_;
    movie_ = nullptr;  // closed whatever the outcome
    std::string why;
    if (!image_module().movie_close(movie, true, &why))
        throw EnvironmentError(name_ + ": cannot finish the movie (" + why + ")");
}

}  // namespace mflm
