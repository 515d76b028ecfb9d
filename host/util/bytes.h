// bytes.h — a file's bytes, and their FNV-1a 64 hashes: byte by byte (a scene's content's
// identity, the fingerprints) and a word at a time (the chunked files' checksum). Both start from
// 1469598103934665603, mflm's from its first file (not FNV's standard basis).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mflm {

std::uint64_t fnv1a(const unsigned char* p, std::size_t n, std::uint64_t h = 1469598103934665603ull);

// FNV-1a taken a little-endian u64 word at a time (the bytes from the first, in words of 8 from
// it; the last few bytes one by one), fed piece by piece: the checksum of the chunked files from
// .radani version 3 and checkpoint version 7 on, eight times fewer multiplications than fnv1a
// (a 27 MB answer hashed in 4 ms, not 30).
class WordHash {
public:
    void add(const unsigned char* p, std::size_t n);
    std::uint64_t value() const;  // of the bytes added so far

private:
    std::uint64_t h_ = 1469598103934665603ull;
    unsigned char pending_[8] = {};  // the bytes of a word not yet whole
    std::size_t n_pending_ = 0;
};

// h taken on over the bytes of n values at p (a fingerprint of fields, a table), or of one value.
template <class T>
void fnv1a_mix(std::uint64_t& h, const T* p, std::size_t n) {
    h = fnv1a(reinterpret_cast<const unsigned char*>(p), n * sizeof(T), h);
}
template <class T>
void fnv1a_mix(std::uint64_t& h, const T& v) {
    fnv1a_mix(h, &v, 1);
}

// Reads a whole file; throws InputError naming it as `kind` when it cannot be opened.
std::vector<unsigned char> read_whole_file(const std::string& path, const std::string& kind);

}  // namespace mflm
