// bytes.cpp — reading a file whole, hashing bytes.
#include "util/bytes.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "util/error.h"

namespace mflm {

std::uint64_t fnv1a(const unsigned char* p, std::size_t n, std::uint64_t h) {
    for (std::size_t i = 0; i < n; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

namespace {
constexpr std::uint64_t kFnvPrime = 1099511628211ull;
}  // namespace

void WordHash::add(const unsigned char* p, std::size_t n) {
    std::size_t i = 0;
    while (n_pending_ > 0 && n_pending_ < 8 && i < n) pending_[n_pending_++] = p[i++];
    if (n_pending_ == 8) {
        std::uint64_t w;
        std::memcpy(&w, pending_, 8);
        h_ = (h_ ^ w) * kFnvPrime;
        n_pending_ = 0;
    }
    for (; i + 8 <= n; i += 8) {
        std::uint64_t w;
        std::memcpy(&w, p + i, 8);
        h_ = (h_ ^ w) * kFnvPrime;
    }
    for (; i < n; ++i) pending_[n_pending_++] = p[i];
}

std::uint64_t WordHash::value() const { return fnv1a(pending_, n_pending_, h_); }

std::vector<unsigned char> read_whole_file(const std::string& path, const std::string& kind) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, not a " + kind);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the " + kind);
    if (!std::filesystem::is_regular_file(path, ec))  // a pipe, a FIFO: read as it comes
        return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size < 0) throw InputError(path + ": cannot read the " + kind);
    std::vector<unsigned char> bytes(static_cast<std::size_t>(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
        throw InputError(path + ": cannot read the " + kind + " (it changed while being read?)");
    return bytes;
}

}  // namespace mflm
