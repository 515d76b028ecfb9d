// merge_job.cpp — parts checked against each other (scene, options, shape), laid out as blocks of
// frames each pooling its chains, then merged block by block (each file read once when all fit in
// memory, else read again as it is merged: one part in memory at a time).
#include "pipeline/merge_job.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <unordered_map>

#include "animation/radiosity_animation.h"
#include "engine/chain_sums.h"
#include "io/radani.h"
#include "util/bytes.h"
#include "util/error.h"
#include "util/memory.h"
#include "util/progress.h"

namespace mflm {
namespace {

void mix_string(std::uint64_t& h, const std::string& s) { fnv1a_mix(h, s.data(), s.size()); }

// What every part of one solve shares but the frames' answers: the patches, meshes, shared
// vertices, cover, deforming rows, groups' nodes and the cameras (not their per-frame poses).
std::uint64_t shape_hash(const RadiosityAnimation& r) {
    static_assert(std::is_trivially_copyable<AnimationPatch>::value, "patches are hashed as bytes");
    std::uint64_t h = fnv1a(nullptr, 0);
    for (const AnimationPatch& p : r.patches) {  // field by field: no padding is hashed
        fnv1a_mix(h, &p.area, 1);
        fnv1a_mix(h, &p.normal, 1);
        fnv1a_mix(h, &p.reflectance, 1);
        fnv1a_mix(h, &p.emission, 1);
        fnv1a_mix(h, &p.group, 1);
        fnv1a_mix(h, &p.n_corners, 1);
        fnv1a_mix(h, p.corners, 4);
    }
    for (const AnimationMesh& m : r.meshes) {
        mix_string(h, m.name);
        fnv1a_mix(h, &m.node, 1);
        fnv1a_mix(h, &m.first, 1);
        fnv1a_mix(h, &m.count, 1);
        fnv1a_mix(h, &m.group, 1);
    }
    fnv1a_mix(h, r.group_nodes.data(), r.group_nodes.size());
    fnv1a_mix(h, r.cover.data(), r.cover.size());
    fnv1a_mix(h, r.deformed_row.data(), r.deformed_row.size());
    fnv1a_mix(h, r.vertices.data(), r.vertices.size());
    fnv1a_mix(h, r.corner_vertex.data(), r.corner_vertex.size());
    for (const AnimationCamera& c : r.cameras) {
        mix_string(h, c.name);
        mix_string(h, c.camera_name);
        fnv1a_mix(h, &c.node, 1);
        fnv1a_mix(h, &c.yfov, 1);
        fnv1a_mix(h, &c.aspect, 1);
    }
    return h;
}

// A part as pass one saw it (its answers dropped).
struct PartInfo {
    std::string path;
    SolvePart part;
    int first = 0, last = 0;
    std::uint64_t scene_hash = 0, shape = 0;
    std::string scene_name;
    std::vector<std::uint32_t> frame_solution;
    std::uint64_t chain_end() const { return part.first_chain + part.chains; }
};

std::string frames_text(int a, int b) {
    return a == b ? "frame " + std::to_string(a) : "frames " + std::to_string(a) + "-" + std::to_string(b);
}
std::string chains_text(std::uint64_t a, std::uint64_t end) {
    return end == a + 1 ? "chain " + std::to_string(a) : "chains " + std::to_string(a) + "-" + std::to_string(end - 1);
}
std::string describe(const PartInfo& p) {
    std::string s = p.path + " (" + frames_text(p.first, p.last);
    if (!p.part.every_chain()) s += ", " + chains_text(p.part.first_chain, p.chain_end());
    return s + ")";
}

// Reads `path` and checks it is a part of the same solve as `ref` (null: it is the first).
RadiosityAnimation read_part(const std::string& path, const PartInfo* ref, PartInfo& info) {
    RadiosityAnimation r = read_radani(path);
    if (!r.has_part)
        throw InputError(path + ": written by an mflm that does not record which part of a solve it is; "
                         "solve it again with this mflm");
    info.path = path;
    info.part = r.part;
    info.first = r.first_frame;
    info.last = r.last_frame;
    info.scene_hash = r.scene_hash;
    info.scene_name = r.scene_name;
    info.shape = shape_hash(r);
    info.frame_solution = r.frame_solution;
    if (!r.part.every_chain() && r.part.chains > 1 && r.chain_radiosity.empty())
        throw InputError(path + ": a part of " + std::to_string(r.part.chains) + " chains without each chain's radiosity "
                         "(CHNB): it cannot be pooled; solve it again");
    if (!ref) return r;
    if (info.scene_hash != ref->scene_hash || info.scene_name != ref->scene_name)
        throw InputError(path + ": a part of another scene (" + info.scene_name + ") than " + ref->path + " (" +
                         ref->scene_name + ")");
    if (info.part.options_hash != ref->part.options_hash)
        throw InputError(path + ": solved with other options (" + info.part.options + ") than " + ref->path + " (" +
                         ref->part.options + ")");
    if (info.part.whole_first != ref->part.whole_first || info.part.whole_last != ref->part.whole_last)
        throw InputError(path + ": a part of an animation of " + frames_text(info.part.whole_first, info.part.whole_last) +
                         ", " + ref->path + " of " + frames_text(ref->part.whole_first, ref->part.whole_last) +
                         " (another scene file, or --fps, under the same name)");
    if (info.shape != ref->shape || info.part.chains_total != ref->part.chains_total)
        throw InputError(path + ": meshed otherwise than " + ref->path +
                         " (another of the file's scenes, --scene, or another file under the same name)");
    return r;
}

// The parts' animations: those read while checking are kept when every part fits in memory at
// once (half the memory limit), so each file is read once; else each is read again when merged.
class PartStore {
public:
    explicit PartStore(bool keep) : keep_(keep) {}
    void read(const std::string& path, const PartInfo* ref, PartInfo& info) {
        RadiosityAnimation r = read_part(path, ref, info);
        if (keep_) kept_.emplace(&info, std::move(r));
    }
    RadiosityAnimation take(const PartInfo& info, const PartInfo& ref) {
        const auto it = kept_.find(&info);
        if (it == kept_.end()) {
            PartInfo again;
            return read_part(info.path, &ref, again);
        }
        RadiosityAnimation r = std::move(it->second);
        kept_.erase(it);
        return r;
    }

private:
    bool keep_;
    std::unordered_map<const PartInfo*, RadiosityAnimation> kept_;
};

// The parts of one block of frames, in chain order, and the chains they pool.
struct Block {
    int first = 0, last = 0;
    std::vector<const PartInfo*> parts;
    std::uint64_t chains = 0;
};

// The chains of one block: in order, no overlap; gaps said in `missing`.
void check_chains(Block& b, std::uint64_t total, std::vector<std::string>& missing) {
    std::sort(b.parts.begin(), b.parts.end(),
              [](const PartInfo* x, const PartInfo* y) { return x->part.first_chain < y->part.first_chain; });
    std::uint64_t at = 0;
    for (std::size_t i = 0; i < b.parts.size(); ++i) {
        const PartInfo& p = *b.parts[i];
        if (p.part.first_chain < at)
            throw InputError(describe(p) + " and " + describe(*b.parts[i - 1]) + " overlap: give each chain once");
        if (p.part.first_chain > at)
            missing.push_back(chains_text(at, p.part.first_chain) + " of " + frames_text(b.first, b.last));
        if (p.frame_solution != b.parts[0]->frame_solution)
            throw InputError(describe(p) + ": its frames' states differ from " + describe(*b.parts[0]));
        at = p.chain_end();
        b.chains += p.part.chains;
    }
    if (at < total) missing.push_back(chains_text(at, total) + " of " + frames_text(b.first, b.last));
}

// The parts as blocks of frames in order, each with its chains; throws for overlaps, and for
// gaps unless `partial` (then said in `missing`).
std::vector<Block> plan_blocks(const std::vector<PartInfo>& infos, int want_first, int want_last, bool partial,
                               std::vector<std::string>& missing) {
    std::vector<Block> blocks;
    for (const PartInfo& p : infos) {
        if (p.first < want_first || p.last > want_last)
            throw InputError(describe(p) + ": outside the " + frames_text(want_first, want_last) + " to merge");
        auto it = std::find_if(blocks.begin(), blocks.end(),
                               [&](const Block& b) { return b.first == p.first && b.last == p.last; });
        if (it == blocks.end()) it = blocks.insert(blocks.end(), Block{p.first, p.last, {}, 0});
        it->parts.push_back(&p);
    }
    std::sort(blocks.begin(), blocks.end(), [](const Block& a, const Block& b) { return a.first < b.first; });
    std::vector<std::string> frame_gaps;
    for (std::size_t i = 0; i < blocks.size(); ++i) {
        if (i > 0 && blocks[i].first <= blocks[i - 1].last)
            throw InputError(describe(*blocks[i].parts[0]) + " and " + describe(*blocks[i - 1].parts[0]) +
                             " overlap: give each frame in one range of parts");
        const int from = i == 0 ? want_first : blocks[i - 1].last + 1;
        if (blocks[i].first > from) {
            if (partial && i > 0)
                throw InputError("--partial: " + frames_text(from, blocks[i].first - 1) +
                                 " are missing between the parts; an animation is one run of frames, so merge "
                                 "the parts on either side apart");
            frame_gaps.push_back(frames_text(from, blocks[i].first - 1) + " (no part)");
        }
        check_chains(blocks[i], infos[0].part.chains_total, missing);
    }
    if (blocks.back().last < want_last) frame_gaps.push_back(frames_text(blocks.back().last + 1, want_last) + " (no part)");
    missing.insert(missing.begin(), frame_gaps.begin(), frame_gaps.end());
    if (!missing.empty() && !partial) {
        std::string list;
        for (const auto& m : missing) list += (list.empty() ? "" : "; ") + m;
        throw InputError("the parts do not cover the solve: missing " + list +
                         " (solve those parts, or --partial writes what is there)");
    }
    return blocks;
}

// One block's answers: its solutions' radiosity and standard error, pooled from its chain parts
// as the one-process solve pools its chains.
struct BlockAnswers {
    std::vector<float> radiosity, standard_error;
};

// Appends block answers to `out` frame by frame: a solution of the same state as one already in
// `out` (a pose held across two parts), and so equal to the bit, is shared, as one solve shares it.
class Appender {
public:
    explicit Appender(RadiosityAnimation& out) : out_(out) {}
    void append(const RadiosityAnimation& part, BlockAnswers& a) {
        const std::size_t n = out_.patches.size() * 3, rows = part.deformed_rows();
        const int solutions = part.solution_count();
        std::vector<std::uint32_t> global(static_cast<std::size_t>(solutions));
        for (int s = 0; s < solutions; ++s) {
            const float* b = a.radiosity.data() + std::size_t(s) * n;
            const float* e = a.standard_error.empty() ? nullptr : a.standard_error.data() + std::size_t(s) * n;
            const glm::vec3* d = rows ? part.deformed_corners.data() + std::size_t(s) * rows * 3 : nullptr;
            const bool known = part.part.state_hash.size() == std::size_t(solutions);
            global[std::size_t(s)] = place(b, e, d, n, rows * 3, known ? &part.part.state_hash[std::size_t(s)] : nullptr);
        }
        for (int f = 0; f < part.frame_count(); ++f) table_.push_back(global[part.solution_of(f)]);
        for (std::size_t g = 0; g < out_.group_forward.size(); ++g)
            out_.group_forward[g].insert(out_.group_forward[g].end(), part.group_forward[g].begin(),
                                         part.group_forward[g].end());
        for (std::size_t c = 0; c < out_.cameras.size(); ++c)
            out_.cameras[c].world.insert(out_.cameras[c].world.end(), part.cameras[c].world.begin(),
                                         part.cameras[c].world.end());
        out_.last_frame = part.last_frame;
    }
    // the frame table, kept only where frames share solutions
    void finish() {
        out_.part.state_hash = known_ ? std::move(hashes_) : std::vector<std::uint64_t>();
        out_.solutions = count_;
        bool own = count_ == table_.size();
        for (std::size_t f = 0; own && f < table_.size(); ++f) own = table_[f] == f;
        if (own) table_.clear();
        out_.frame_solution = std::move(table_);
        if (out_.frame_solution.empty()) out_.solutions = 0;
    }

private:
    std::uint32_t place(const float* b, const float* e, const glm::vec3* d, std::size_t n, std::size_t corners,
                        const std::uint64_t* state) {
        if (state) {
            auto [lo, hi] = by_state_.equal_range(*state);
            for (auto it = lo; it != hi; ++it) {
                const std::size_t at = std::size_t(it->second) * n;
                if (std::memcmp(out_.radiosity.data() + at, b, n * sizeof(float)) == 0 &&
                    (!e || std::memcmp(out_.standard_error.data() + at, e, n * sizeof(float)) == 0) &&
                    (!d || std::memcmp(out_.deformed_corners.data() + std::size_t(it->second) * corners, d,
                                       corners * sizeof(glm::vec3)) == 0))
                    return it->second;
            }
            by_state_.emplace(*state, count_);
        }
        known_ = known_ && state;
        hashes_.push_back(state ? *state : 0);
        out_.radiosity.insert(out_.radiosity.end(), b, b + n);
        if (e) out_.standard_error.insert(out_.standard_error.end(), e, e + n);
        if (d) out_.deformed_corners.insert(out_.deformed_corners.end(), d, d + corners);
        return count_++;
    }

    RadiosityAnimation& out_;
    std::vector<std::uint32_t> table_;
    std::uint32_t count_ = 0;
    std::unordered_multimap<std::uint64_t, std::uint32_t> by_state_;
    std::vector<std::uint64_t> hashes_;  // per solution of out_, its state's
    bool known_ = true;
};

// A block's answers: its one part's, or its chain parts' chains summed in chain order.
BlockAnswers pool_block(const Block& b, RadiosityAnimation& first, bool keep_error, PartStore& store) {
    BlockAnswers a;
    if (b.parts.size() == 1 && b.parts[0]->part.every_chain()) {
        a.radiosity = std::move(first.radiosity);
        if (keep_error) a.standard_error = std::move(first.standard_error);
        return a;
    }
    const std::size_t n = first.radiosity.size();
    ChainSums sums(n);
    for (std::size_t i = 0; i < b.parts.size(); ++i) {
        RadiosityAnimation other = i == 0 ? RadiosityAnimation() : store.take(*b.parts[i], *b.parts[0]);
        const RadiosityAnimation& r = i == 0 ? first : other;
        const std::vector<float>& chains = r.chain_radiosity;
        if (chains.empty()) {  // a part of one chain holds it as its answer, to the bit
            sums.add(r.radiosity.data(), 0, n);
            continue;
        }
        for (std::uint64_t c = 0; c < b.parts[i]->part.chains; ++c) sums.add(chains.data() + c * n, 0, n);
    }
    a.radiosity.resize(n);
    if (keep_error && b.chains > 1) a.standard_error.resize(n);
    sums.finish_into(double(b.chains), a.radiosity.data(), a.standard_error.empty() ? nullptr : a.standard_error.data());
    return a;
}

}  // namespace

MergeResult run_merge_job(const MergeJob& job) {
    const auto t0 = std::chrono::steady_clock::now();
    if (job.parts.empty()) throw UsageError("merge: name the parts to merge");
    // pass one: every part read and checked (and kept, when they all fit)
    std::vector<PartInfo> infos(job.parts.size());
    std::uint64_t bytes = 0;
    for (const auto& p : job.parts) {
        std::error_code ec;
        const auto size = std::filesystem::file_size(p, ec);
        bytes += ec ? 0 : size;
    }
    const std::uint64_t limit = default_memory_limit_bytes();
    PartStore store(limit > 0 && 2 * bytes < limit);
    for (std::size_t i = 0; i < job.parts.size(); ++i) store.read(job.parts[i], i ? &infos[0] : nullptr, infos[i]);
    const SolvePart& whole = infos[0].part;
    // (default: the animation, and on to the last frame a part solved past its end)
    int last_solved = whole.whole_last;
    for (const PartInfo& p : infos) last_solved = std::max(last_solved, p.last);
    const int want_first = job.first_frame.value_or(whole.whole_first), want_last = job.last_frame.value_or(last_solved);
    if (want_last < want_first) throw UsageError("--frames: the range is empty or reversed");
    MergeResult res;
    const std::vector<Block> blocks = plan_blocks(infos, want_first, want_last, job.partial, res.missing);
    res.chains = whole.chains_total;
    for (const Block& b : blocks) res.chains = std::min(res.chains, b.chains);
    // pass two: block by block
    Progress progress("merge");
    RadiosityAnimation out;
    Appender appender(out);
    for (std::size_t i = 0; i < blocks.size(); ++i) {
        RadiosityAnimation first = store.take(*blocks[i].parts[0], infos[0]);
        if (i == 0) {  // the parts' shared data, its frames and answers then appended block by block
            out = first;
            out.radiosity.clear();
            out.standard_error.clear();
            out.chain_radiosity.clear();
            out.deformed_corners.clear();
            out.frame_solution.clear();
            for (auto& g : out.group_forward) g.clear();
            for (auto& c : out.cameras) c.world.clear();
        }
        BlockAnswers a = pool_block(blocks[i], first, res.chains > 1, store);
        appender.append(first, a);
        progress.update(double(i + 1) / double(blocks.size()));
    }
    appender.finish();
    out.part.first_chain = 0;
    out.part.chains = res.chains;
    if (std::any_of(blocks.begin(), blocks.end(), [&](const Block& b) { return b.chains < whole.chains_total; })) {
        // some chains missing: the file is an answer of its own, no longer a part of the solve
        // (merged with the missing chains' parts it would count its chains again)
        const std::string mark = "partial " + std::to_string(res.chains);
        fnv1a_mix(out.part.options_hash, mark.data(), mark.size());
        out.part.options += "; a --partial merge of " + std::to_string(res.chains) + " of its " +
                            std::to_string(whole.chains_total) + " chains";
        out.part.chains_total = res.chains;
    }
    out.error_batches = static_cast<std::uint32_t>(res.chains);
    if (res.chains < 2) out.standard_error.clear();
    write_radani(out, job.output_path);
    progress.finish();
    res.parts = infos.size();
    res.first_frame = out.first_frame;
    res.last_frame = out.last_frame;
    res.frames = out.frame_count();
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
}

}  // namespace mflm
