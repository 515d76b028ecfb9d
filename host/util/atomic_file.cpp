// atomic_file.cpp — temporary, fsync, rename; the temporary removed whatever fails.
#include "util/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>
#include <utility>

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

}  // namespace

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

AtomicFile::AtomicFile(const std::string& path, const std::string& what)
    : path_(path), what_(what), tmp_(temporary_for(fs::path(path)).string()) {}

AtomicFile::~AtomicFile() {
    if (stream_) std::fclose(stream_);  // (an unnamed file is gone with it)
    if (committed_) return;
    std::error_code ec;
    fs::remove(tmp_, ec);
}

namespace {

// the directory the target (and so its temporary) goes in
fs::path directory_of(const std::string& path) {
    const fs::path dir = fs::path(path).parent_path();
    return dir.empty() ? fs::path(".") : dir;
}

}  // namespace

std::string AtomicFile::unwritable() const {
    const fs::path dir = directory_of(path_);
    return ::access(dir.c_str(), W_OK | X_OK) == 0 ? std::string() : std::string(std::strerror(errno));
}

std::FILE* AtomicFile::stream(bool unnamed_only) {
    if (stream_ || !open_error_.empty()) return stream_;
    const fs::path dir = directory_of(path_);
#ifdef O_TMPFILE
    // (named at commit through /proc/self/fd: where /proc is missing, a named temporary)
    const int fd = ::access("/proc/self/fd", X_OK) == 0 ? ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0666) : -1;
    if (fd >= 0) {
        stream_ = ::fdopen(fd, "wb");
        if (stream_) {
            unnamed_ = true;
            return stream_;
        }
        ::close(fd);
    }
#endif
    if (unnamed_only) return nullptr;
    stream_ = std::fopen(tmp_.c_str(), "wb");  // (a filesystem without unnamed files)
    if (!stream_) open_error_ = std::strerror(errno);
    return stream_;
}

void AtomicFile::sync_written() {
    if (stream_ && std::fflush(stream_) == 0) ::fdatasync(::fileno(stream_));
}

namespace {

// Gives the unnamed file `fd` the name `name` (a file of that name a dead process left is
// replaced); where the system refuses the link, its bytes are copied into a new file of that name.
bool name_unnamed(int fd, const std::string& name) {
    const std::string proc = "/proc/self/fd/" + std::to_string(fd);
    for (int attempt = 0; attempt < 2; ++attempt) {
        if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, name.c_str(), AT_SYMLINK_FOLLOW) == 0) return true;
        if (errno != EEXIST || ::unlink(name.c_str()) != 0) break;
    }
    const int to = ::open(name.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (to < 0) return false;
    bool ok = ::lseek(fd, 0, SEEK_SET) == 0;
    char buf[1 << 16];
    for (ssize_t n; ok && (n = ::read(fd, buf, sizeof buf)) != 0;)
        ok = n > 0 && ::write(to, buf, std::size_t(n)) == n;
    ok = ok && ::fsync(to) == 0;
    return ::close(to) == 0 && ok;
}

// Flushes, syncs and closes a stream; an unnamed one is given `name` before it is closed.
bool settle_stream(std::FILE* fp, bool unnamed, const std::string& name) {
    bool ok = std::fflush(fp) == 0 && ::fsync(::fileno(fp)) == 0;
    if (ok && unnamed) ok = name_unnamed(::fileno(fp), name);
    return std::fclose(fp) == 0 && ok;
}

}  // namespace

void AtomicFile::commit(bool written, const std::string& why) {
    MFLM_CHECK(!committed_, path_ << " committed twice");
    auto fail = [&](const std::string& message) { throw EnvironmentError(path_ + ": " + message); };
    if (!open_error_.empty()) fail("cannot write " + what_ + " (" + open_error_ + ")");
    if (!written) fail("cannot write " + what_ + (why.empty() ? "" : " (" + why + ")"));
    std::FILE* fp = std::exchange(stream_, nullptr);
    errno = 0;
    if (!(fp ? settle_stream(fp, unnamed_, tmp_) : sync_file(tmp_)))
        fail("writing " + what_ + " failed (" + std::string(errno ? std::strerror(errno) : "disk full?") + ")");
    std::error_code ec;
    fs::rename(tmp_, path_, ec);
    if (ec) fail("cannot move " + what_ + " into place");
    committed_ = true;
}

void write_atomically(const std::string& path, const std::string& what,
                      const std::function<bool(const std::string& tmp, std::string* why)>& write) {
    AtomicFile file(path, what);
    std::string why;
    const bool ok = write(file.tmp(), &why);  // (what it throws: the temporary removed with `file`)
    file.commit(ok, why);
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
