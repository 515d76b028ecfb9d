// visibility_list.h — a line's visibility list for one frame (static hits merged with that frame's
// dynamic hits) and the sends it implies under the facing-pair rule.
#pragma once
#include <cstdint>
#include <vector>

#include "shared/mflm_shared.h"

namespace mflm {

constexpr std::uint32_t kNoReceiver = 0xffffffffu;

// Patch `from` sends through its front along the line; `to` receives, or kNoReceiver when the
// power is lost (the void, or the back of the next surface).
struct Send {
    std::uint32_t from;
    std::uint32_t to;
};

// Which patches can ever hold power (they emit or reflect) and which can receive (they reflect).
struct PatchRoles {
    std::vector<std::uint8_t> can_send;
    std::vector<std::uint8_t> can_receive;
};

// Appends the sends of one sorted visibility list. Hit k crossed from its back (n.d > 0) faces
// the next hit, crossed from its front it faces the previous one; the neighbour receives when the
// line meets its front (DESIGN: "every front crossing sends, received or lost").
void append_sends(const MfHit* hits, std::size_t m, const PatchRoles& roles,
                  std::vector<Send>& out);

// Merges two sorted lists (static and one frame's dynamic hits) into `out`.
void merge_lists(const MfHit* a, std::size_t na, const MfHit* b, std::size_t nb,
                 std::vector<MfHit>& out);

}  // namespace mflm
