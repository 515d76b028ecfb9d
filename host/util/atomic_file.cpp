// atomic_file.cpp — temporary, fsync, rename; the temporary removed whatever fails.
#include "util/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>

#include "util/error.h"

namespace mflm {
namespace {

namespace fs = std::filesystem;

// "frame_0001.tmp.PID.N.png" beside "frame_0001.png": unique to this process and call
fs::path temporary_for(const fs::path& target) {
    static std::atomic<unsigned> counter{0};
    return target.parent_path() / (target.stem().string() + ".tmp." + std::to_string(::getpid()) +
                                   "." + std::to_string(counter++) + target.extension().string());
}

bool sync_file(const fs::path& p) {
    const int fd = ::open(p.c_str(), O_RDONLY);
    if (fd < 0) return false;
    const bool ok = ::fsync(fd) == 0;
    return ::close(fd) == 0 && ok;
}

bool write_bytes(const std::string& tmp, const void* data, std::size_t n, std::string* why) {
    std::FILE* fp = std::fopen(tmp.c_str(), "wb");
    if (!fp) {
        *why = std::strerror(errno);
        return false;
    }
    bool ok = std::fwrite(data, 1, n, fp) == n;
    ok = std::fflush(fp) == 0 && ok;
    ok = std::fclose(fp) == 0 && ok;
    if (!ok) *why = "disk full?";
    return ok;
}

}  // namespace

void write_atomically(const std::string& path, const std::string& what,
                      const std::function<bool(const std::string& tmp, std::string* why)>& write) {
    const fs::path target(path);
    const fs::path tmp = temporary_for(target);
    auto fail = [&](const std::string& message) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw EnvironmentError(path + ": " + message);
    };
    std::string why;
    bool ok = false;
    try {
        ok = write(tmp.string(), &why);
    } catch (...) {
        std::error_code ec;
        fs::remove(tmp, ec);
        throw;
    }
    if (!ok) fail("cannot write " + what + (why.empty() ? "" : " (" + why + ")"));
    if (!sync_file(tmp)) fail("writing " + what + " failed (disk full?)");
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) fail("cannot move " + what + " into place");
}

void write_file_atomically(const std::string& path, const std::vector<unsigned char>& bytes) {
    write_atomically(path, "the output", [&](const std::string& tmp, std::string* why) {
        return write_bytes(tmp, bytes.data(), bytes.size(), why);
    });
}

void write_text_atomically(const std::string& path, const std::string& what, const std::string& text) {
    write_atomically(path, what, [&](const std::string& tmp, std::string* why) {
        return write_bytes(tmp, text.data(), text.size(), why);
    });
}

}  // namespace mflm
