// checkpoint.cpp — "MFLMCKPT", version, then chunks STAT (where the solve stands), CNTR (the
// current chain's counters), SUMS (the pass's finished chains' sums), DONE (the earlier passes'
// answers; from the second pass on), CHNB (a chain part's chains so far) and END! (checksum). The tables are written to disk as they are (ChunkedFileWriter).
#include "io/checkpoint.h"

#include "engine/solve_parts.h"
#include "io/binary_file.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/version.h"

namespace mflm {
namespace {

constexpr char kMagic[8] = {'M', 'F', 'L', 'M', 'C', 'K', 'P', 'T'};
// 2: each patch's last two receivers; 3: kept across chains; 4: sums of the pass only, DONE;
// 5: chains independent (no RCVR), a chain part's CHNB
// 6: a patch's first receivers in a chain, one per frame; 7: the checksum a word at a time
constexpr std::uint32_t kVersion = 7;
const char* const kKind = "checkpoint";

static_assert(std::is_trivially_copyable<SolveCounts>::value, "SolveCounts is saved as bytes");
static_assert(std::is_trivially_copyable<StageTimes>::value, "StageTimes is saved as bytes");

}  // namespace

std::uint64_t solve_fingerprint(std::uint64_t scene_hash, const FrameRange& frames,
                                float patch_size, std::size_t patches, const SolveOptions& opt,
                                int group) {
    std::uint64_t h = answer_fingerprint(scene_hash, frames.fps, patch_size, patches, opt);
    fnv1a_mix(h, frames.first);
    fnv1a_mix(h, frames.last);
    fnv1a_mix(h, group);
    fnv1a_mix(h, opt.first_chain);
    fnv1a_mix(h, opt.last_chain);
    return h;
}

void write_checkpoint(const Checkpoint& c, const std::string& path) {
    const SolverCheckpoint& s = c.state;
    ByteWriter head;
    head.put_array(kMagic, 8);
    head.put(kVersion);
    head.put(static_cast<std::uint32_t>(0));
    ByteWriter stat;
    stat.put(c.fingerprint);
    stat.put(static_cast<std::int32_t>(c.group));
    stat.put(static_cast<std::int32_t>(s.pass));
    stat.put(s.chain);
    stat.put(s.next_line);
    stat.put(static_cast<std::uint32_t>(s.in_chain));
    stat.put(s.counts);
    stat.put(s.times);
    head.chunk("STAT", stat);
    // the tables go to disk from where they are (memory_plan.h: no copy of them but the snapshot)
    using W = ChunkedFileWriter;
    const auto& k = s.counters;
    write_atomically(path, "the checkpoint", [&](const std::string& tmp, std::string* why) {
        W out(tmp);
        out.bytes(head);
        if (s.in_chain) {
            out.begin_chunk("CNTR", W::vector_bytes(k.unshot) + W::vector_bytes(k.accumulated) +
                                        W::vector_bytes(k.shot_exit) + W::vector_bytes(k.total) +
                                        W::vector_bytes(k.receivers));
            out.put_vector(k.unshot);
            out.put_vector(k.accumulated);
            out.put_vector(k.shot_exit);
            out.put_vector(k.total);
            out.put_vector(k.receivers);
        }
        out.begin_chunk("SUMS", W::vector_bytes(s.sum) + W::vector_bytes(s.sumsq));
        out.put_vector(s.sum);
        out.put_vector(s.sumsq);
        if (!s.finished.empty()) {
            out.begin_chunk("DONE", W::vector_bytes(s.finished) + W::vector_bytes(s.finished_error));
            out.put_vector(s.finished);
            out.put_vector(s.finished_error);
        }
        if (!s.chain_radiosity.empty()) {
            out.begin_chunk("CHNB", W::vector_bytes(s.chain_radiosity));
            out.put_vector(s.chain_radiosity);
        }
        return out.finish(why);
    });
}

Checkpoint read_checkpoint(const std::string& path) {
    const std::vector<unsigned char> bytes = read_whole_file(path, kKind);
    if (bytes.size() < 16 || std::memcmp(bytes.data(), kMagic, 8) != 0)
        throw InputError(path + ": not an mflm checkpoint");
    std::uint32_t version;
    std::memcpy(&version, bytes.data() + 8, 4);
    if (version != kVersion)
        throw InputError(path + ": checkpoint version " + std::to_string(version) +
                         " is not this mflm's (" + std::to_string(kVersion) +
                         "); solve again without --resume");
    Checkpoint c;
    SolverCheckpoint& s = c.state;
    bool have_stat = false, have_cntr = false, have_sums = false;
    for (const Chunk& ch : split_chunks(bytes, path, kKind)) {
        ByteReader rd(ch.body, ch.size, path, std::string(kKind) + ", chunk " + ch.tag);
        if (ch.tag == "STAT") {
            c.fingerprint = rd.get<std::uint64_t>();
            c.group = rd.get<std::int32_t>();
            s.pass = rd.get<std::int32_t>();
            s.chain = rd.get<std::uint64_t>();
            s.next_line = rd.get<std::uint64_t>();
            s.in_chain = rd.get<std::uint32_t>() != 0;
            s.counts = rd.get<SolveCounts>();
            s.times = rd.get<StageTimes>();
            have_stat = true;
        } else if (ch.tag == "CNTR") {
            s.counters.unshot = rd.get_vector<float>();
            s.counters.accumulated = rd.get_vector<float>();
            s.counters.shot_exit = rd.get_vector<float>();
            s.counters.total = rd.get_vector<double>();
            s.counters.receivers = rd.get_vector<std::uint32_t>();
            have_cntr = true;
        } else if (ch.tag == "CHNB") {
            s.chain_radiosity = rd.get_vector<float>();
        } else if (ch.tag == "SUMS") {
            s.sum = rd.get_vector<double>();
            s.sumsq = rd.get_vector<double>();
            have_sums = true;
        } else if (ch.tag == "DONE") {
            s.finished = rd.get_vector<float>();
            s.finished_error = rd.get_vector<float>();
        } else {
            throw InputError(path + ": corrupt checkpoint (unknown chunk " + ch.tag + ")");
        }
    }
    if (!have_stat || !have_sums || have_cntr != s.in_chain)
        throw InputError(path + ": corrupt checkpoint (chunks missing)");
    return c;
}

}  // namespace mflm
