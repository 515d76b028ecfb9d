// visibility_list.cpp — merge of sorted hit lists and the facing-pair rule.
#include "engine/visibility_list.h"

#include <utility>

#include <algorithm>

#include "engine/line_batch.h"
#include "engine/patch_scene.h"

namespace mflm {

namespace {

bool met_front(const MfHit& h) { return (h.patch_side & MF_FRONT_BIT) != 0; }
std::uint32_t patch_of(const MfHit& h) { return h.patch_side & MF_PATCH_MASK; }

// One side of a pair of neighbouring clusters: `from` sends toward `to` (null: lost); the other
// receivers of `to`'s cluster side are mirrored.
void send_across(const MfHit* from, const MfHit* to, const MfHit* to_b, const MfHit* to_e,
                 const PatchRoles& roles, std::vector<Send>& out) {
    const std::uint32_t i = patch_of(*from);
    if (!roles.can_send[i]) return;
    std::uint32_t j = to ? patch_of(*to) : kNoReceiver;
    if (j != kNoReceiver && !roles.can_receive[j]) j = kNoReceiver;
    out.push_back(Send{i, j});
    if (j == kNoReceiver) return;
    for (const MfHit* h = to_b; h != to_e; ++h)
        if (h != to && met_front(*h) == met_front(*to) && roles.can_receive[patch_of(*h)])
            out.push_back(Send{i, patch_of(*h) | kMirrorBit});
}

// Whether hits a then b of opposite sides, within kBackToBackT, are one place. Met front then
// back, they are alike one place or two (nothing crosses between them); back then front, two
// faces of a closed room's edge face each other across the clipped corner.
bool one_place(const MfHit& a, const MfHit& b, const PatchRoles& roles) {
    if (met_front(a) || roles.normal.empty()) return true;
    const std::uint32_t i = patch_of(a), j = patch_of(b);
    const std::int32_t si = roles.space[i];
    if (si != roles.space[j] || si == kChangingSpace) return true;
    return glm::dot(roles.normal[i], roles.normal[j]) < kBackToBackCos;
}

}  // namespace

const MfHit* cluster_end(const MfHit* b, const MfHit* end, const PatchRoles& roles) {
    const MfHit* e = b + 1;
    while (e != end && e->t - b->t <= kCoincidentT &&
           (met_front(*e) == met_front(e[-1]) ||
            (e->t - e[-1].t <= kBackToBackT && one_place(e[-1], *e, roles))))
        ++e;
    return e;
}

const MfHit* cluster_representative(const MfHit* b, const MfHit* e, bool front,
                                    const PatchRoles& roles) {
    const MfHit* best = e;
    auto rank = [&](const MfHit* h) {
        return std::pair<int, std::uint32_t>(roles.can_receive[patch_of(*h)] ? 0 : 1, patch_of(*h));
    };
    for (const MfHit* h = b; h != e; ++h)
        if (met_front(*h) == front && (best == e || rank(h) < rank(best))) best = h;
    return best;
}

PatchRoles patch_roles(const PatchScene& ps) {
    PatchRoles r;
    const std::size_t P = ps.patch_count();
    r.can_send.resize(P);
    r.can_receive.resize(P);
    for (std::size_t p = 0; p < P; ++p) {
        const bool reflects = glm::any(glm::greaterThan(ps.reflectance[p], glm::vec3(0.0f)));
        const bool emits = glm::any(glm::greaterThan(ps.emission[p], glm::vec3(0.0f)));
        r.can_receive[p] = reflects;
        r.can_send[p] = reflects || emits;
    }
    r.normal = ps.normal;
    r.space.resize(P);
    for (std::size_t p = 0; p < P; ++p)
        r.space[p] = ps.deformed.row_of(p) >= 0 ? kChangingSpace : ps.group[p] < 0 ? kStaticSpace : ps.group[p];
    return r;
}

void append_sends(const MfHit* hits, std::size_t m, const PatchRoles& roles,
                  std::vector<Send>& out) {
    if (m == 0) return;
    // clusters: hits at one place on the line
    const MfHit* end = hits + m;
    const MfHit* prev_b = nullptr;  // the previous cluster
    const MfHit* prev_e = nullptr;
    for (const MfHit* b = hits; b != end;) {
        // a run of one side (copies of a face), or a front-met hit just before a back-met one
        // (two faces back to back, whose order rounding may have swapped)
        const MfHit* e = cluster_end(b, end, roles);
        // this cluster's front-met side faces back, toward the previous cluster's back-met side
        const MfHit* f = cluster_representative(b, e, true, roles);
        const MfHit* pb = prev_b ? cluster_representative(prev_b, prev_e, false, roles) : nullptr;
        if (pb == prev_e) pb = nullptr;
        if (f != e) send_across(f, pb, prev_b, prev_e, roles, out);
        if (pb) send_across(pb, f != e ? f : nullptr, b, e, roles, out);
        prev_b = b;
        prev_e = e;
        b = e;
    }
    // the last cluster's back-met side faces the void
    const MfHit* pb = cluster_representative(prev_b, prev_e, false, roles);
    if (pb != prev_e) send_across(pb, nullptr, prev_b, prev_e, roles, out);
}

void merge_lists(const MfHit* a, std::size_t na, const MfHit* b, std::size_t nb,
                 std::vector<MfHit>& out) {
    out.resize(na + nb);
    std::merge(a, a + na, b, b + nb, out.begin(), hit_before);
}

}  // namespace mflm
