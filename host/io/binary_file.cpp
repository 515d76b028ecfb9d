// binary_file.cpp — chunked little-endian files with a checksum, written atomically.
#include "io/binary_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "util/error.h"

namespace mflm {

void ByteWriter::put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
}

void ByteWriter::chunk(const char tag[4], const ByteWriter& body) {
    bytes.insert(bytes.end(), tag, tag + 4);
    put(static_cast<std::uint64_t>(body.bytes.size()));
    bytes.insert(bytes.end(), body.bytes.begin(), body.bytes.end());
}

ChunkedFileWriter::ChunkedFileWriter(const std::string& path)
    : fp_(std::fopen(path.c_str(), "wb")) {
    if (!fp_) {
        ok_ = false;
        error_ = std::strerror(errno);
    }
}

ChunkedFileWriter::ChunkedFileWriter(std::FILE* stream) : fp_(stream), owns_(false) {
    if (!fp_) {
        ok_ = false;
        error_ = "it could not be opened";
    }
}

ChunkedFileWriter::~ChunkedFileWriter() {
    if (fp_ && owns_) std::fclose(fp_);
}

void ChunkedFileWriter::write(const void* p, std::size_t n) {
    if (!ok_ || n == 0) return;
    const auto* b = static_cast<const unsigned char*>(p);
    if (in_chunk_ && n > chunk_left_) {
        ok_ = false;
        error_ = "a chunk longer than its length (a bug)";
        return;
    }
    hash_.add(b, n);
    if (std::fwrite(b, 1, n, fp_) != n) {
        ok_ = false;
        error_ = std::strerror(errno);
    }
    if (in_chunk_) chunk_left_ -= n;
}

void ChunkedFileWriter::chunk(const char tag[4], const ByteWriter& body) {
    begin_chunk(tag, body.bytes.size());
    bytes(body);
}

void ChunkedFileWriter::begin_chunk(const char tag[4], std::uint64_t length) {
    if (chunk_left_ != 0) {
        ok_ = false;
        error_ = "a chunk shorter than its length (a bug)";
    }
    in_chunk_ = false;  // (the chunk's header is not its body)
    write(tag, 4);
    put(length);
    chunk_left_ = length;
    in_chunk_ = true;
}

bool ChunkedFileWriter::finish(std::string* why) {
    if (chunk_left_ != 0 && ok_) {
        ok_ = false;
        error_ = "a chunk shorter than its length (a bug)";
    }
    ByteWriter sum;
    sum.put(hash_.value());
    in_chunk_ = false;
    chunk_left_ = 0;
    chunk("END!", sum);
    if (fp_) {
        const bool flushed = std::fflush(fp_) == 0;
        if (!flushed && ok_) error_ = std::strerror(errno);
        const bool closed = !owns_ || std::fclose(fp_) == 0;
        ok_ = ok_ && flushed && closed;
        fp_ = nullptr;
    }
    if (!ok_) *why = error_.empty() ? "disk full?" : error_;
    return ok_;
}

std::string ByteReader::get_string() {
    const auto len = get<std::uint32_t>();
    need(1, len);
    std::string s(reinterpret_cast<const char*>(p_ + at_), len);
    at_ += len;
    return s;
}

void ByteReader::need(std::size_t size, std::uint64_t count) {
    if (count > (n_ - at_) / size)
        throw InputError(path_ + ": corrupt " + what_ + " (too short)");
}

std::vector<Chunk> split_chunks(const std::vector<unsigned char>& bytes, const std::string& path,
                                const std::string& kind, bool byte_checksum) {
    std::vector<Chunk> chunks;
    std::size_t at = 16;
    while (at < bytes.size()) {
        if (bytes.size() - at < 12) throw InputError(path + ": truncated " + kind);
        char tag[5] = {0};
        std::memcpy(tag, bytes.data() + at, 4);
        std::uint64_t len;
        std::memcpy(&len, bytes.data() + at + 4, 8);
        if (len > bytes.size() - at - 12) throw InputError(path + ": truncated " + kind);
        const unsigned char* body = bytes.data() + at + 12;
        if (std::string(tag) == "END!") {
            std::uint64_t sum = 0;
            if (len < 8) throw InputError(path + ": corrupt " + kind + " (end chunk)");
            std::memcpy(&sum, body, 8);
            WordHash words;
            if (!byte_checksum) words.add(bytes.data(), at);
            if (sum != (byte_checksum ? fnv1a(bytes.data(), at) : words.value()))
                throw InputError(path + ": corrupt " + kind + " (checksum mismatch)");
            if (at + 12 + len != bytes.size())
                throw InputError(path + ": corrupt " + kind + " (bytes after the end)");
            return chunks;
        }
        chunks.push_back({tag, body, static_cast<std::size_t>(len)});
        at += 12 + static_cast<std::size_t>(len);
    }
    throw InputError(path + ": truncated " + kind + " (no end chunk)");
}

}  // namespace mflm
