/* global_lines.cl — global line generation (uniform line density through the bounding sphere). */
#include "shared/mflm_shared.h"

/* Writes lines first_line .. first_line + n - 1; the kernels that intersect regenerate their lines
   from the same function, so this one serves the host's checks and tests. */
__kernel void global_lines(__constant MfLineParams* prm, ulong first_line, uint n,
                           __global MfLine* out) {
    uint i = get_global_id(0);
    if (i >= n) return;
    MfLineParams p = *prm;
    out[i] = mf_global_line(&p, first_line + i);
}
