// binary_file.h — little-endian chunked files (tag, length, bytes; an "END!" chunk with the
// word-wise FNV-1a 64 checksum of every byte before it: WordHash), written atomically: the .radani and the checkpoint.
#pragma once
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "util/bytes.h"

namespace mflm {

// Bytes of a file (or of one chunk's body) being built.
class ByteWriter {
public:
    template <class T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable<T>::value, "plain data only");
        const auto* p = reinterpret_cast<const unsigned char*>(&v);
        bytes.insert(bytes.end(), p, p + sizeof(T));
    }
    void put_string(const std::string& s);
    template <class T>
    void put_array(const T* v, std::size_t n) {
        static_assert(std::is_trivially_copyable<T>::value, "plain data only");
        const auto* p = reinterpret_cast<const unsigned char*>(v);
        bytes.insert(bytes.end(), p, p + n * sizeof(T));
    }
    // a length-prefixed vector
    template <class T>
    void put_vector(const std::vector<T>& v) {
        put(static_cast<std::uint64_t>(v.size()));
        put_array(v.data(), v.size());
    }
    // appends a chunk: tag, body length, body
    void chunk(const char tag[4], const ByteWriter& body);
    std::vector<unsigned char> bytes;
};

// A chunked file written to disk as it goes, so its big tables are never copied into a buffer:
// bytes made by a ByteWriter (the header, small chunks), chunks whose body length is given first
// and whose body is then put piece by piece, and END! with the checksum of every byte before it
// (docs/radani.md: the chunk framing).
class ChunkedFileWriter {
public:
    explicit ChunkedFileWriter(const std::string& path);
    // Into a stream someone else opened and closes (AtomicFile::stream; null: it could not be
    // opened, which finish reports); finish flushes it.
    explicit ChunkedFileWriter(std::FILE* stream);
    ~ChunkedFileWriter();
    ChunkedFileWriter(const ChunkedFileWriter&) = delete;
    ChunkedFileWriter& operator=(const ChunkedFileWriter&) = delete;
    void bytes(const ByteWriter& w) { write(w.bytes.data(), w.bytes.size()); }
    void chunk(const char tag[4], const ByteWriter& body);
    void begin_chunk(const char tag[4], std::uint64_t length);
    template <class T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable<T>::value, "plain data only");
        write(&v, sizeof(T));
    }
    template <class T>
    void put_vector(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable<T>::value, "plain data only");
        put(static_cast<std::uint64_t>(v.size()));
        write(v.data(), v.size() * sizeof(T));
    }
    template <class T>
    static std::uint64_t vector_bytes(const std::vector<T>& v) { return 8 + v.size() * sizeof(T); }
    // END!, flushed and closed (a stream given: flushed); false with `why` set when anything
    // failed (disk full, a chunk given another length than its puts)
    bool finish(std::string* why);

private:
    void write(const void* p, std::size_t n);
    std::FILE* fp_ = nullptr;
    bool owns_ = true;  // fp_ is closed here
    WordHash hash_;
    std::uint64_t chunk_left_ = 0;  // bytes the open chunk's body still owes
    bool in_chunk_ = false;
    bool ok_ = true;
    std::string error_;
};

// Reads one chunk's body; running past its end throws InputError naming the file and chunk.
class ByteReader {
public:
    ByteReader(const unsigned char* p, std::size_t n, std::string path, std::string what)
        : p_(p), n_(n), path_(std::move(path)), what_(std::move(what)) {}
    template <class T>
    T get() {
        T v;
        need(sizeof(T), 1);
        std::memcpy(&v, p_ + at_, sizeof(T));
        at_ += sizeof(T);
        return v;
    }
    std::string get_string();
    template <class T>
    void get_array(T* v, std::size_t n) {
        need(sizeof(T), n);
        std::memcpy(static_cast<void*>(v), p_ + at_, n * sizeof(T));
        at_ += n * sizeof(T);
    }
    template <class T>
    std::vector<T> get_vector() {
        const auto n = get<std::uint64_t>();
        need(sizeof(T), n);
        std::vector<T> v(static_cast<std::size_t>(n));
        get_array(v.data(), v.size());
        return v;
    }
    std::size_t left() const { return n_ - at_; }

private:
    void need(std::size_t size, std::uint64_t count);
    const unsigned char* p_;
    std::size_t n_, at_ = 0;
    std::string path_, what_;
};

// One chunk of a file read whole.
struct Chunk {
    std::string tag;
    const unsigned char* body;
    std::size_t size;
};

// Splits a chunked file after its 16-byte header into chunks, checking every length and the
// END! checksum (WordHash; byte_checksum: fnv1a, as .radani versions 1 and 2 were written);
// `kind` names the file type in messages (".radani file", "checkpoint").
std::vector<Chunk> split_chunks(const std::vector<unsigned char>& bytes, const std::string& path,
                                const std::string& kind, bool byte_checksum = false);

}  // namespace mflm
