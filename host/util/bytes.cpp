// bytes.cpp — reading a file whole, hashing bytes.
#include "util/bytes.h"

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

std::vector<unsigned char> read_whole_file(const std::string& path, const std::string& kind) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the " + kind);
    return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

}  // namespace mflm
