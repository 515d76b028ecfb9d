// visibility_list.h — a line's visibility list for one frame (static hits merged with that frame's
// dynamic hits) and the sends it implies under the facing-pair rule.
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "shared/mflm_shared.h"

namespace mflm {

struct PatchScene;

constexpr std::uint32_t kNoReceiver = 0xffffffffu;
static_assert(kNoReceiver == MF_NO_SOURCE, "a light's rays leave no patch, in the kernels too");
// Send::to with this bit: a mirror receiver, a coincident copy of the receiver (a duplicated or
// overlapping face) that takes the same power into its radiosity but never sends it on.
constexpr std::uint32_t kMirrorBit = 0x80000000u;
// Hits closer than this along a line (in the line's parameter, its chord being t in [0, 1]) are
// one place: a cluster of coincident faces.
constexpr float kCoincidentT = MF_COINCIDENT_T;  // (the kernels' nearest cut keeps it)
// Hits of opposite sides are one place only when closer still (a rounding apart: the two sides
// of a face), so faces meeting at an edge still see each other along a line grazing it.
constexpr float kBackToBackT = 2.5e-7f;
// ...and, a face met from behind just before one met on its front, only when their normals are
// opposite within about 2.6 degrees: the two sides of a double-sided face, not the two walls of a
// closed room's edge that a line clips (whose inside segment may be shorter than any rounding).
constexpr float kBackToBackCos = -0.999f;
// PatchRoles::space of a static patch, and of a deforming one (its normal changes by frame)
constexpr std::int32_t kStaticSpace = -1;
constexpr std::int32_t kChangingSpace = -2;

// Patch `from` sends through its front along the line; `to` receives, or kNoReceiver when the
// power is lost (the void, or the back of the next surface).
struct Send {
    std::uint32_t from;
    std::uint32_t to;
};

// Which patches can ever hold power (they emit or reflect) and which can receive (they reflect);
// and what tells two sides of a face from two faces at an edge: each patch's normal in its space
// (world for static patches, its motion group's for a rigid one). Without normals (empty) every
// pair of opposite sides within kBackToBackT is one place.
struct PatchRoles {
    std::vector<std::uint8_t> can_send;
    std::vector<std::uint8_t> can_receive;
    std::vector<glm::vec3> normal;
    std::vector<std::int32_t> space;  // kStaticSpace, a rigid group's index, or kChangingSpace
};

// Appends the sends of one sorted visibility list. Hits crossed from their back (n.d > 0) face
// the next place on the line, hits crossed from their front the previous one; the neighbour
// receives when the line meets its front (every front crossing sends: its power is received,
// or lost to the void). Coincident hits (within kCoincidentT) are one place: one of each side sends and
// receives for it, the other receivers of that side are mirrored, the rest is hidden — so a
// duplicated face neither leaks light between its copies nor doubles it, and a face touching
// another exchanges nothing with it.
void append_sends(const MfHit* hits, std::size_t m, const PatchRoles& roles,
                  std::vector<Send>& out);

// The end of the cluster of a sorted list that begins at b: the hits at one place on the line
// (copies of a face, each within kCoincidentT of b; or a face's two sides, whose order rounding
// may have swapped, within kBackToBackT of each other and, met back then front, of opposite
// normals). Faces of different spaces (a moving one against a static one) are taken for two
// sides: their normals at the frame are not known here.
const MfHit* cluster_end(const MfHit* b, const MfHit* end, const PatchRoles& roles);

// The representative of one side of a cluster [b, e): of its hits met from the front (or the
// back), the lowest patch that can receive, else the lowest patch -- the same copy on every line,
// whatever order rounding gave the cluster; e when the side is empty.
const MfHit* cluster_representative(const MfHit* b, const MfHit* e, bool front,
                                    const PatchRoles& roles);

// The roles of a scene's patches: a patch receives when it reflects, sends when it reflects or
// emits.
PatchRoles patch_roles(const PatchScene& ps);

// Merges two sorted lists (static and one frame's dynamic hits) into `out`.
void merge_lists(const MfHit* a, std::size_t na, const MfHit* b, std::size_t nb,
                 std::vector<MfHit>& out);

}  // namespace mflm
