// visibility_list.cpp — merge of sorted hit lists and the facing-pair rule.
#include "engine/visibility_list.h"

#include <algorithm>

#include "engine/line_batch.h"

namespace mflm {

void append_sends(const MfHit* hits, std::size_t m, const PatchRoles& roles,
                  std::vector<Send>& out) {
    for (std::size_t k = 0; k < m; ++k) {
        const std::uint32_t i = hits[k].patch_side & MF_PATCH_MASK;
        if (!roles.can_send[i]) continue;
        const bool front = (hits[k].patch_side & MF_FRONT_BIT) != 0;
        std::uint32_t to = kNoReceiver;
        if (front) {
            // the front faces back along the line; the previous surface faces it when the line
            // leaves that surface through its front, i.e. meets it from its back (n.d > 0)
            if (k > 0 && !(hits[k - 1].patch_side & MF_FRONT_BIT))
                to = hits[k - 1].patch_side & MF_PATCH_MASK;
        } else {
            if (k + 1 < m && (hits[k + 1].patch_side & MF_FRONT_BIT))
                to = hits[k + 1].patch_side & MF_PATCH_MASK;
        }
        if (to != kNoReceiver && !roles.can_receive[to]) to = kNoReceiver;
        out.push_back(Send{i, to});
    }
}

void merge_lists(const MfHit* a, std::size_t na, const MfHit* b, std::size_t nb,
                 std::vector<MfHit>& out) {
    out.resize(na + nb);
    std::merge(a, a + na, b, b + nb, out.begin(), hit_before);
}

}  // namespace mflm
