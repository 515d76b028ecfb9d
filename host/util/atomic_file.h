// atomic_file.h — an output file appears whole or not at all: written to a temporary beside it
// (a name no other writer uses, keeping the target's extension for writers that choose the
// format by it), synced to disk, then renamed over the target; on failure the temporary is gone.
#pragma once
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace mflm {

// The same in steps, for a file written part by part while other work goes on. The writer
// either opens the temporary by name (tmp(): it opens and closes it) or writes stream(): an
// unnamed file in the target's directory where the filesystem has them (O_TMPFILE), so that
// nothing is left behind even when the process is killed, else the named temporary. commit()
// syncs it, names it and renames it over the target. Destroyed uncommitted, the temporary is
// gone.
class AtomicFile {
public:
    AtomicFile(const std::string& path, const std::string& what);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    const std::string& tmp() const { return tmp_; }
    // Why the target's directory cannot take the file (empty: it can, as far as the permissions
    // say): asked before long work whose output would be lost at its end.
    std::string unwritable() const;
    // opened for writing on the first call (null when it cannot be: commit says why), closed by
    // commit; unnamed_only: null, and nothing opened, where the filesystem has no unnamed files
    std::FILE* stream(bool unnamed_only = false);
    // What stream() holds so far on disk now (its writer's buffers flushed first), so the commit's
    // sync is left the rest; failures are the commit's to find
    void sync_written();
    // The temporary is whole: synced and renamed into place. written false (the filler's
    // failure, `why` saying it): nothing is, and EnvironmentError names the target and `what`.
    void commit(bool written, const std::string& why);

private:
    std::string path_, what_, tmp_;
    std::FILE* stream_ = nullptr;
    bool unnamed_ = false;  // stream_ is an O_TMPFILE file, named only at commit
    std::string open_error_;
    bool committed_ = false;
};

// Calls write(tmp) to fill the temporary (the callee opens and closes it; it throws, or returns
// false with `why` set, when it cannot), then syncs and renames it over `path`. Failures are
// EnvironmentErrors naming `path` and `what` ("the image", "the profile").
void write_atomically(const std::string& path, const std::string& what,
                      const std::function<bool(const std::string& tmp, std::string* why)>& write);

void write_file_atomically(const std::string& path, const std::vector<unsigned char>& bytes);
// Writes n bytes to `path` (created or truncated): false, `why` set, when it cannot.
bool write_bytes(const std::string& path, const void* data, std::size_t n, std::string* why);
void write_text_atomically(const std::string& path, const std::string& what, const std::string& text);

}  // namespace mflm
