// frame_states.cpp — a frame's state as bytes (what the engine reads of it), hashed; equal
// frames found and the per-frame tables cut down to one frame per state.
#include "engine/frame_states.h"

#include <cstring>
#include <unordered_map>

#include "engine/patch_scene.h"
#include "util/bytes.h"
#include "util/error.h"

namespace mflm {
namespace {

template <class T>
void put(std::vector<unsigned char>& out, const T* p, std::size_t n) {
    const auto* b = reinterpret_cast<const unsigned char*>(p);
    out.insert(out.end(), b, b + n * sizeof(T));
}

// Everything the engine reads of frame f (0-based), as bytes: equal bytes, equal solves.
std::vector<unsigned char> state_bytes(const PatchScene& ps, int f) {
    const std::size_t F = std::size_t(f);
    std::vector<unsigned char> out;
    for (std::size_t gi = 0; gi < ps.groups.size(); ++gi) {
        // a deforming mesh's group of another frame holds no shape at this one
        if (ps.groups[gi].only_frame >= 0 && ps.groups[gi].only_frame != f) continue;
        const MotionGroup& g = ps.tables_of(gi);
        put(out, &g.forward[F], 1);
        put(out, &g.inverse[F], 1);
        put(out, &g.frame_boxes[6 * F], 6);
    }
    const MaterialFrames& mf = ps.material_frames;
    if (mf.rows() > 0) {
        put(out, &mf.reflectance[F * mf.rows()], mf.rows());
        put(out, &mf.emission[F * mf.rows()], mf.rows());
    }
    const DeformedPatches& d = ps.deformed;
    if (d.rows() > 0) {
        put(out, &d.corners[F * d.rows() * 3], d.rows() * 3);
        put(out, &d.area[F * d.rows()], d.rows());
    }
    for (const LightSource& l : ps.lights) {
        put(out, &l.position[F], 1);
        put(out, &l.direction[F], 1);
        put(out, &l.intensity[F], 1);
        put(out, &l.vers_inner[F], 1);
        put(out, &l.vers_outer[F], 1);
    }
    return out;
}

template <class T>
void keep_rows(std::vector<T>& table, std::size_t per_frame, const std::vector<int>& frames) {
    if (per_frame == 0) return;
    std::vector<T> kept;
    kept.reserve(frames.size() * per_frame);
    for (int f : frames) {
        const auto from = table.begin() + std::ptrdiff_t(std::size_t(f) * per_frame);
        kept.insert(kept.end(), from, from + std::ptrdiff_t(per_frame));
    }
    table = std::move(kept);
}

// The motion groups of the kept frames (`kept`, in order): every set of per-frame tables cut to
// them; a deforming mesh's group of frame f kept as frame slot[f] (-1: removed), the others
// renumbered, its node's tables moved to its first kept group where the first was removed.
// Patches and meshes follow their groups' new indices.
void keep_groups(PatchScene& ps, const std::vector<int>& kept, const std::vector<int>& slot) {
    std::vector<int> new_index(ps.groups.size(), -1);
    std::vector<int> holder(ps.groups.size(), -1);  // per group holding tables: the kept group holding them now
    std::vector<MotionGroup> out;
    for (std::size_t g = 0; g < ps.groups.size(); ++g) {
        MotionGroup& mg = ps.groups[g];
        if (mg.tables < 0) {
            keep_rows(mg.forward, 1, kept);
            keep_rows(mg.inverse, 1, kept);
            keep_rows(mg.frame_boxes, 6, kept);
        }
        if (mg.only_frame >= 0) {
            if (slot[std::size_t(mg.only_frame)] < 0) continue;
            mg.only_frame = slot[std::size_t(mg.only_frame)];
        }
        const std::size_t h = mg.tables < 0 ? g : std::size_t(mg.tables);
        if (holder[h] >= 0) {
            mg.tables = holder[h];
        } else {  // the first kept group reading h's tables holds them from now on
            if (h != g) {
                mg.forward = std::move(ps.groups[h].forward);
                mg.inverse = std::move(ps.groups[h].inverse);
                mg.frame_boxes = std::move(ps.groups[h].frame_boxes);
            }
            mg.tables = -1;
            holder[h] = int(out.size());
        }
        new_index[g] = int(out.size());
        out.push_back(std::move(mg));
    }
    // a deforming mesh's patches and mesh name its first frame's group: where that frame is
    // dropped, the first kept frame's group of the same node
    for (std::size_t g = 0; g < ps.groups.size(); ++g) {
        if (new_index[g] >= 0 || ps.groups[g].only_frame < 0) continue;
        for (std::size_t k = 0; k < out.size() && new_index[g] < 0; ++k)
            if (out[k].only_frame >= 0 && out[k].node == ps.groups[g].node) new_index[g] = int(k);
    }
    ps.groups = std::move(out);
    for (auto& g : ps.group)
        if (g >= 0) {
            MFLM_CHECK(new_index[std::size_t(g)] >= 0, "a patch's group was dropped");
            g = new_index[std::size_t(g)];
        }
    for (auto& m : ps.meshes)
        if (m.group >= 0) m.group = new_index[std::size_t(m.group)];
}

// Every per-frame table of ps (motion groups, animated materials, deformed corners, lights) cut
// to frames `kept` (0-based, in order); slot[f] is frame f's index among them (-1: dropped).
void keep_frame_rows(PatchScene& ps, const std::vector<int>& kept, const std::vector<int>& slot,
                     bool deformed_kept = false) {
    keep_groups(ps, kept, slot);
    MaterialFrames& mf = ps.material_frames;
    keep_rows(mf.reflectance, mf.rows(), kept);
    keep_rows(mf.emission, mf.rows(), kept);
    DeformedPatches& d = ps.deformed;
    if (!deformed_kept) {
        keep_rows(d.corners, d.rows() * 3, kept);
        keep_rows(d.area, d.rows(), kept);
    }
    for (LightSource& l : ps.lights) {
        keep_rows(l.position, 1, kept);
        keep_rows(l.direction, 1, kept);
        keep_rows(l.intensity, 1, kept);
        keep_rows(l.vers_inner, 1, kept);
        keep_rows(l.vers_outer, 1, kept);
    }
}

}  // namespace

FrameStates find_frame_states(const PatchScene& ps) {
    FrameStates st;
    const int k = ps.frames.count();
    st.of_frame.resize(std::size_t(k));
    std::unordered_multimap<std::uint64_t, std::uint32_t> by_hash;  // hash -> state
    for (int f = 0; f < k; ++f) {
        const std::vector<unsigned char> bytes = state_bytes(ps, f);
        const std::uint64_t h = fnv1a(bytes.data(), bytes.size());
        std::int64_t found = -1;
        auto [lo, hi] = by_hash.equal_range(h);
        for (auto it = lo; it != hi && found < 0; ++it)
            if (state_bytes(ps, st.first_frame[it->second]) == bytes) found = it->second;
        if (found < 0) {
            found = st.count();
            st.first_frame.push_back(f);
            st.hash.push_back(h);
            by_hash.emplace(h, std::uint32_t(found));
        }
        st.of_frame[std::size_t(f)] = std::uint32_t(found);
    }
    return st;
}

void keep_distinct_states(PatchScene& ps) {
    FrameStates st = find_frame_states(ps);
    if (!st.every_frame_its_own()) {
        std::vector<int> slot(st.of_frame.size(), -1);  // a state's first frame stands for it
        for (std::size_t s = 0; s < st.first_frame.size(); ++s) slot[std::size_t(st.first_frame[s])] = int(s);
        keep_frame_rows(ps, st.first_frame, slot);
    }
    ps.states = std::move(st);
}

void keep_frames(PatchScene& ps, const FrameRange& part, bool deformed_kept) {
    MFLM_CHECK(ps.states.first_frame.empty(), "keep_frames after keep_distinct_states");
    MFLM_CHECK(part.first >= ps.frames.first && part.last <= ps.frames.last && part.count() > 0,
               "frames " << part.first << "-" << part.last << " of " << ps.frames.first << "-" << ps.frames.last);
    if (part.first == ps.frames.first && part.last == ps.frames.last) return;
    std::vector<int> kept, slot(std::size_t(ps.frames.count()), -1);
    for (int f = part.first; f <= part.last; ++f) {
        slot[std::size_t(f - ps.frames.first)] = int(kept.size());
        kept.push_back(f - ps.frames.first);
    }
    keep_frame_rows(ps, kept, slot, deformed_kept);
    ps.frames.first = part.first;
    ps.frames.last = part.last;
}

}  // namespace mflm
