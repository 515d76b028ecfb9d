// radani.h — the .radani file (docs/radani.md): a radiosity animation (animation/
// radiosity_animation.h) written atomically (radani_write.cpp), read with every size and checksum
// verified (radani.cpp).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "animation/radiosity_animation.h"
#include "io/binary_file.h"
#include "util/atomic_file.h"

namespace mflm {

// 2: frames may share a solution (FSOL; a file without that table was written as version 1);
// 3: the END! checksum a word at a time (WordHash; 1 and 2 still read, byte by byte)
constexpr std::uint32_t kRadaniVersion = 3;
// the first bytes of every .radani (then the version, the flags and the chunks)
constexpr char kRadaniMagic[8] = {'M', 'F', 'L', 'M', 'R', 'A', 'D', 'A'};
// Writes `path` atomically (a temporary file beside it, then rename). Throws EnvironmentError
// when it cannot be written.
void write_radani(const RadiosityAnimation& r, const std::string& path);

// The same in two steps, so the part of the file a solve does not change (its scene: patches,
// meshes, groups, cameras, the vertex index; most of a few-frame file) goes to disk while the
// solve runs, and only the answers are left for its end. Nothing is in place until finish();
// destroyed before, or the process killed, nothing is left (an unnamed file: AtomicFile::stream;
// a filesystem without them gets the scene's bytes at the end, as write_radani writes them).
class RadaniWriter {
public:
    // (throws EnvironmentError at once when the directory cannot take the file: AtomicFile::unwritable)
    explicit RadaniWriter(const std::string& path);
    ~RadaniWriter();
    RadaniWriter(const RadaniWriter&) = delete;
    RadaniWriter& operator=(const RadaniWriter&) = delete;
    // Everything before the answers, from r (its vertices indexed: index_patch_vertices)
    void write_scene(const RadiosityAnimation& r);
    // r's answers (radiosity, standard error, a chain part's chains) and the checksum; the file
    // synced and renamed into place. Throws EnvironmentError when it cannot be written. (r's
    // other fields are those write_scene took.)
    void finish(const RadiosityAnimation& r);

private:
    AtomicFile file_;
    std::unique_ptr<ChunkedFileWriter> out_;
    ByteWriter scene_;  // the scene's bytes, kept for finish where no unnamed file is to be had
    bool scene_written_ = false;
};

// Reads and verifies `path`; throws InputError for a missing, truncated, corrupt or newer file.
RadiosityAnimation read_radani(const std::string& path);
// The same from the file's bytes; `path` names it in messages.
RadiosityAnimation read_radani_from_memory(const std::vector<unsigned char>& bytes, const std::string& path);

}  // namespace mflm
