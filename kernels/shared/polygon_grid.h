/* polygon_grid.h — a hit's patch from its place in a polygon cut into a regular grid (compiled as
   OpenCL C and as C++, like mflm_shared.h, whose MfTriangle and grid words it reads). */
#ifndef MFLM_POLYGON_GRID_H
#define MFLM_POLYGON_GRID_H
#include "mflm_shared.h"

#ifdef __OPENCL_VERSION__
#define MF_AS_FLOAT(u) as_float(u)
#else
#include <cstring>
namespace mflm {
inline float mf_as_float(mf_u32 u) {
    float f;
    std::memcpy(&f, &u, sizeof f);
    return f;
}
#define MF_AS_FLOAT(u) mf_as_float(u)
#endif

MF_HOT int mf_clamp_int(int x, int lo, int hi) { return x < lo ? lo : x > hi ? hi : x; }

/* The piece of a midpoint cut (contact_refine.cpp) the point (s, t) of a patch lies in, (s, t)
   moved into the piece's own coordinates (its first corner, along its edges to the second and
   the last). */
MF_HOT int mf_cut_piece(int triangle, float* s, float* t) {
    const float a = *s, b = *t;
    if (!triangle) {
        const int hu = a >= 0.5f, hv = b >= 0.5f;
        *s = 2.0f * a - (hu ? 1.0f : 0.0f);
        *t = 2.0f * b - (hv ? 1.0f : 0.0f);
        return hv ? (hu ? 2 : 3) : (hu ? 1 : 0);
    }
    if (a >= 0.5f) {
        *s = 2.0f * a - 1.0f;
        *t = 2.0f * b;
        return 1;
    }
    if (b >= 0.5f) {
        *s = 2.0f * a;
        *t = 2.0f * b - 1.0f;
        return 2;
    }
    if (a + b < 0.5f) {
        *s = 2.0f * a;
        *t = 2.0f * b;
        return 0;
    }
    *s = 2.0f * (a + b) - 1.0f; /* the middle piece (m01, m12, m20) */
    *t = 1.0f - 2.0f * a;
    return 3;
}

/* The patch a hit with weights bary (of the triangle's v1 and v2) lies on, from the triangle's
   word: the patch itself for a patch's own triangle; with MF_GRID_BIT, by the grid record it
   indexes in `table`, the cell of the polygon's regular grid
   the point falls in, numbered as the mesher numbers them (meshing/patch_mesher.cpp): a
   parallelogram's cells row by row (v), u within a row; a triangle's row j holds the cells
   between v = j/n and (j+1)/n, each cell (i, j) its lower patch, then the upper one (u + v above
   the cell's diagonal) where the row has it; then, where the cell was cut (the record's cell
   table), the piece of each cut the point is in. Cells and pieces are half-open,
   so each point of the polygon is on exactly one patch. */
MF_HOT mf_u32 mf_grid_patch(mf_u32 word, MF_GLOBAL const mf_u32* table, const float bary[2]) {
    if ((word & MF_GRID_BIT) == 0u) return word;
    MF_GLOBAL const mf_u32* rec = table + (word & ~MF_GRID_BIT);
    const mf_u32 patch = rec[0], grid = rec[1], cells = rec[4];
    const mf_u32 kind = (grid >> 28) & 3u;
    const int swap = (grid & MF_GRID_SWAP) != 0u;
    const float b1 = swap ? bary[1] : bary[0], b2 = swap ? bary[0] : bary[1];
    const int nu = (int)(grid & 0x3fffu), nv = (int)((grid >> 14) & 0x3fffu);
    float u = b1, v = b2;
    if (kind != MF_GRID_TRIANGLE) {
        /* the point in the frame (c1 - c0, c3 - c0), then the bilinear map's inverse:
           x = u + sa u v, y = v + sb u v */
        const float sa = MF_AS_FLOAT(rec[2]), sb = MF_AS_FLOAT(rec[3]);
        const float x = kind == MF_GRID_QUAD_LOW ? b1 + b2 * (1.0f + sa) : b1 * (1.0f + sa);
        const float y = kind == MF_GRID_QUAD_LOW ? b2 * (1.0f + sb) : b1 * (1.0f + sb) + b2;
        if (sa == 0.0f && sb == 0.0f) {
            u = x;
            v = y;
        } else {
            const float q = (1.0f + sb * x) - sa * y;
            const float disc = q * q + 4.0f * sa * y;
            v = (2.0f * y) / (q + MF_SQRT(disc > 0.0f ? disc : 0.0f));
            u = x / (1.0f + sa * v);
        }
    }
    const float a = (float)nu * u, b = (float)nv * v;
    const int j = mf_clamp_int((int)b, 0, nv - 1);
    const int triangle = kind == MF_GRID_TRIANGLE;
    mf_u32 cell;
    float s, t; /* the point in the cell's patch: along its first edge, and its last */
    if (!triangle) {
        const int i = mf_clamp_int((int)a, 0, nu - 1);
        cell = (mf_u32)(j * nu + i);
        s = a - (float)i;
        t = b - (float)j;
    } else {
        const int i = mf_clamp_int((int)a, 0, nu - 1 - j);
        const float fa = a - (float)i, fb = b - (float)j;
        const int upper = i + j + 1 < nu && fa + fb > 1.0f;
        cell = (mf_u32)(2 * nu * j - j * j + 2 * i + upper);
        /* the upper patch runs (i+1, j) -> (i+1, j+1) -> (i, j+1) */
        s = upper ? (fa + fb) - 1.0f : fa;
        t = upper ? 1.0f - fa : fb;
    }
    if (cells == MF_NO_CELLS) return patch + cell;
    mf_u32 e = table[cells + cell];
    if ((e & MF_CELL_NODE) != 0u && (table[cells - 1u] & MF_CELLS_MIRRORED) != 0u) {
        const float x = s;
        s = t;
        t = x;
    }
    while ((e & MF_CELL_NODE) != 0u) e = table[(e & ~MF_CELL_NODE) + (mf_u32)mf_cut_piece(triangle, &s, &t)];
    return patch + e;
}

#ifndef __OPENCL_VERSION__
} /* namespace mflm */
#endif

#endif /* MFLM_POLYGON_GRID_H */
