/* intersect_lines.cl — the line kernels as one program: every global line and given ray met with
   the static scene (intersect_static.cl), with the motion groups at every frame
   (intersect_dynamic.cl), and parallel bundles (intersect_bundles.cl). One program because a
   process's start reads each program's bitcode into PoCL's LLVM: their shared traversal and
   headers are then read once, not three times. */
#include "intersect_static.cl"
#include "intersect_dynamic.cl"
#include "intersect_bundles.cl"
