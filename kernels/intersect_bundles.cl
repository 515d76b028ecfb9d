/* intersect_bundles.cl — parallel bundles intersected by rasterizing each triangle onto the
   bundle's grid: a triangle costs its projection, then one exact line test per grid line its
   projected bounds cover, so the work is per hit instead of per traversal step. */
#include "shared/mflm_shared.h"

/* The triangle r0 r1 r2 (world coordinates less the sphere's centre) projected onto bundle
   bd's grid in cell units (the line of cell (row, col) passes through (col, row)), *m the margin
   (a world distance that covers rounding) in cell units, and the rows [*w0, *w1] it may cover.
   Returns 0 when it covers none. */
inline int mf_project_to_grid(const float r0[3], const float r1[3], const float r2[3],
                              const MfBundle* bd, float radius, float margin, uint side,
                              float gx[3], float gy[3], float* m, int* w0, int* w1) {
    const float inv_h = 1.0f / bd->h;
    gx[0] = (r0[0] * bd->u[0] + r0[1] * bd->u[1] + r0[2] * bd->u[2] + radius) * inv_h - bd->jx;
    gx[1] = (r1[0] * bd->u[0] + r1[1] * bd->u[1] + r1[2] * bd->u[2] + radius) * inv_h - bd->jx;
    gx[2] = (r2[0] * bd->u[0] + r2[1] * bd->u[1] + r2[2] * bd->u[2] + radius) * inv_h - bd->jx;
    gy[0] = (r0[0] * bd->v[0] + r0[1] * bd->v[1] + r0[2] * bd->v[2] + radius) * inv_h - bd->jy;
    gy[1] = (r1[0] * bd->v[0] + r1[1] * bd->v[1] + r1[2] * bd->v[2] + radius) * inv_h - bd->jy;
    gy[2] = (r2[0] * bd->v[0] + r2[1] * bd->v[1] + r2[2] * bd->v[2] + radius) * inv_h - bd->jy;
    *m = margin * inv_h;
    const float top = (float)(side - 1u);
    const float x0 = fmax(fmin(gx[0], fmin(gx[1], gx[2])) - *m, 0.0f);
    const float x1 = fmin(fmax(gx[0], fmax(gx[1], gx[2])) + *m, top);
    const float y0 = fmax(fmin(gy[0], fmin(gy[1], gy[2])) - *m, 0.0f);
    const float y1 = fmin(fmax(gy[0], fmax(gy[1], gy[2])) + *m, top);
    /* no cell centre inside the bounds (most small triangles): nothing to test */
    if (!(x0 <= x1) || !(y0 <= y1) || ceil(x0) > floor(x1)) return 0;
    *w0 = (int)ceil(y0);
    *w1 = (int)floor(y1);
    return *w0 <= *w1;
}

/* The columns [*lo, *hi] of row `row` (clamped to [0, side - 1]) that the projected triangle
   (x[k], y[k]) in grid units (cell (row, col) at (col, row)) may cover: the triangle's x-extent
   within the band row +- m, widened by m. Returns 0 when the row holds no such cell. */
inline __attribute__((always_inline)) int mf_row_span(const float x[3], const float y[3], float row, float m, uint side,
                       int* lo, int* hi) {
    const float b0 = row - m, b1 = row + m;
    float xl = INFINITY, xr = -INFINITY;
    for (int e = 0; e < 3; ++e) {
        const int f = e == 2 ? 0 : e + 1;
        const float ya = y[e], yb = y[f], xa = x[e], xb = x[f];
        const float ylo = fmin(ya, yb), yhi = fmax(ya, yb);
        const float c0 = fmax(ylo, b0), c1 = fmin(yhi, b1);
        if (!(c0 <= c1)) continue;
        if (yhi > ylo) {
            /* x where the edge is at c0 and c1: fractions clamped, so x stays on the edge */
            const float s0 = clamp((c0 - ya) / (yb - ya), 0.0f, 1.0f);
            const float s1 = clamp((c1 - ya) / (yb - ya), 0.0f, 1.0f);
            const float p0 = xa + (xb - xa) * s0, p1 = xa + (xb - xa) * s1;
            xl = fmin(xl, fmin(p0, p1));
            xr = fmax(xr, fmax(p0, p1));
        } else {
            xl = fmin(xl, fmin(xa, xb));
            xr = fmax(xr, fmax(xa, xb));
        }
    }
    const float g0 = fmax(xl - m, 0.0f), g1 = fmin(xr + m, (float)(side - 1u));
    if (!(g0 <= g1)) return 0;
    *lo = (int)ceil(g0);
    *hi = (int)floor(g1);
    return *lo <= *hi;
}

/* The first and last row of bundle `b` inside slots [first, first + n) of the line space. */
inline void mf_bundle_rows(ulong first, uint n, ulong b, uint side, int* r0, int* r1) {
    const ulong cells = (ulong)side * side, base = b * cells;
    const ulong lo = first > base ? first - base : 0ul;
    const ulong end = first + n - base; /* > 0: the bundle overlaps the slots */
    const ulong hi = end < cells ? end - 1ul : cells - 1ul;
    *r0 = (int)(lo / side);
    *r1 = (int)(hi / side);
}

/* One triangle (v0 v1 v2 as the exact test takes it; gx gy where it lies on the grid of bundle
   `b` (bd), rows w0..w1 and margin m as mf_project_to_grid gives them): each grid line of slots
   [first, first + n) its projection may cover is tested exactly, as the C++ reference tests mf_line(prm, first + s) --
   moved by `inv` into the triangle's own space when inv is not null. A static hit goes to slot
   s's list (hits[s * cap ...], counts[s] the true number); a dynamic one (inv set) is appended
   to `out` with its slot and frame. */
inline __attribute__((always_inline)) void mf_rasterize(const MfLineParams* p, ulong first, uint n, const MfBundle* bd, ulong b,
                         const float v0[3], const float v1[3], const float v2[3], uint patch,
                         const float gx[3], const float gy[3], float m, int w0, int w1,
                         __global const MfAffine* inv, uint frame, uint cap, __global MfHit* hits,
                         __global uint* counts, uint capacity, __global MfFrameHit* out,
                         volatile __global uint* n_out) {
    const uint side = p->bundle_side;
    const ulong cells = (ulong)side * side;
    int rf, rl;
    mf_bundle_rows(first, n, b, side, &rf, &rl);
    w0 = max(w0, rf);
    w1 = min(w1, rl);
    /* the shear of the bundle's direction, shared by all its lines */
    const MfLine any = mf_bundle_cell_line(p, bd, 0u, 0u);
    float d[3] = {any.d[0], any.d[1], any.d[2]};
    if (inv) mf_apply_affine(inv, any.d, 0.0f, d);
    MfLinePrep lp = mf_prepare_line(any.o, d);
    for (int row = w0; row <= w1; ++row) {
        int c0, c1;
        if (!mf_row_span(gx, gy, (float)row, m, side, &c0, &c1)) continue;
        for (int col = c0; col <= c1; ++col) {
            const ulong slot = b * cells + (ulong)row * side + (ulong)col;
            if (slot < first || slot >= first + n) continue;
            const MfLine line = mf_bundle_cell_line(p, bd, (uint)row, (uint)col);
            if (inv) {
                mf_apply_affine(inv, line.o, 1.0f, lp.o);
            } else {
                lp.o[0] = line.o[0];
                lp.o[1] = line.o[1];
                lp.o[2] = line.o[2];
            }
            float th;
            int front;
            if (!mf_intersect_triangle(&lp, v0, v1, v2, &th, &front)) continue;
            const uint s = (uint)(slot - first);
            const uint ps = patch | (front ? MF_FRONT_BIT : 0u);
            if (inv) {
                const uint at = atomic_inc(n_out);
                if (at < capacity) {
                    out[at].slot = s;
                    out[at].frame = frame;
                    out[at].hit.t = th;
                    out[at].hit.patch_side = ps;
                }
            } else {
                /* the work-item owns the line: no atomic */
                const uint at = counts[s];
                counts[s] = at + 1u;
                if (at < cap) {
                    hits[(size_t)s * cap + at].t = th;
                    hits[(size_t)s * cap + at].patch_side = ps;
                }
            }
        }
    }
}

/* The lanes of `in` that are set, as bits 0..15. */
inline uint mf_lane_mask(int16 in) {
    const int16 bit = in & (int16)(1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 8192,
                                   16384, 32768);
    const int8 b8 = bit.lo | bit.hi;
    const int4 b4 = b8.lo | b8.hi;
    const int2 b2 = b4.lo | b4.hi;
    return (uint)(b2.x | b2.y);
}

/* Sixteen bundles side by side, for the sphere tests: their grid axes, offsets, 1 / h and the
   rows the work-item owns of each (lanes past the work-item's bundles own none). */
typedef struct {
    float16 u0, u1, u2, v0, v1, v2, jx, jy, inv_h, flo, fhi;
} MfBundleLanes;

/* The bundles (bits) on whose grid the sphere sp (centre, radius) may cover a line of the owned
   rows: the square around its projected disk holds a grid point of them. */
inline uint mf_sphere_mask(float4 sp, const MfLineParams* p, const MfBundleLanes* L, float margin,
                           float top) {
    const float sx = sp.x - p->centre[0], sy = sp.y - p->centre[1], sz = sp.z - p->centre[2];
    const float16 gx = (sx * L->u0 + sy * L->u1 + sz * L->u2 + p->radius) * L->inv_h - L->jx;
    const float16 gy = (sx * L->v0 + sy * L->v1 + sz * L->v2 + p->radius) * L->inv_h - L->jy;
    const float16 r = (sp.w + margin) * L->inv_h;
    return mf_lane_mask(islessequal(ceil(fmax(gx - r, 0.0f)), floor(fmin(gx + r, top))) &
                        islessequal(ceil(fmax(gy - r, L->flo)), floor(fmin(gy + r, L->fhi))));
}

/* Work-item (q, c): rows [q * rows_per_item, (q + 1) * rows_per_item) of bundles
   [c * bundles_per_item, (c + 1) * bundles_per_item) of the batch (all_bundles[k] is bundle
   first / M^2 + k; at most MF_MAX_BUNDLES per work-item) against every static triangle: large
   bundles split by rows, small ones grouped, so a launch has a few work-items per core. The work-item owns its rows' lines, so their counts and lists are written without
   atomics and stay in its cache. The triangles come in blocks of sixteen neighbours (the
   hierarchy's order), each with a bounding sphere (`spheres`: centre, radius; then one sphere
   per group of sixteen blocks): a group or block whose sphere misses the rows of every bundle is
   skipped at the cost of its projections. A block that is not is loaded once as structure of
   arrays (`soa`: x0 y0 z0 x1 y1 z1 x2 y2 z2, then the patch words, each array `stride` long,
   padded past n_tris with far-away vertices) and projected sixteen at a time onto each bundle
   its sphere meets; the triangles whose bounds hold a grid point of the rows are rasterized.
   counts[] is zero before the launch and ends as each line's true number of hits, so an
   overflowing line is redone by the host. */
#define MF_MAX_BUNDLES 16
__kernel void intersect_bundles_static(__constant MfLineParams* prm, ulong first, uint n,
                                       __global const MfBundle* all_bundles, uint n_all,
                                       uint bundles_per_item, uint rows_per_item,
                                       __global const float* soa, uint stride, uint n_tris,
                                       __global const float4* spheres, float margin, uint cap,
                                       __global MfHit* hits, __global uint* counts) {
    const uint q = get_global_id(0), c = get_global_id(1);
    const MfLineParams p = *prm;
    const uint side = p.bundle_side;
    if (q * rows_per_item >= side || c * bundles_per_item >= n_all) return;
    /* this work-item's bundles: bundles_per_item of them from the c-th */
    __global const MfBundle* bundles = all_bundles + c * bundles_per_item;
    const uint n_bundles = min(bundles_per_item, n_all - c * bundles_per_item);
    const ulong b0 = first / ((ulong)side * side) + c * bundles_per_item;
    const float top = (float)(side - 1u);
    /* the rows of each bundle this work-item owns (none: flo > fhi), and the bundles as lanes */
    float flo[MF_MAX_BUNDLES], fhi[MF_MAX_BUNDLES];
    float lane[9][MF_MAX_BUNDLES];
    uint live = 0u;
    for (uint k = 0; k < MF_MAX_BUNDLES; ++k) {
        flo[k] = 1.0f;
        fhi[k] = 0.0f;
        for (int a = 0; a < 9; ++a) lane[a][k] = 0.0f;
        if (k >= n_bundles) continue;
        int rf, rl;
        mf_bundle_rows(first, n, b0 + k, side, &rf, &rl);
        const int lo = max(rf, (int)(q * rows_per_item));
        const int hi = min(rl, (int)min((q + 1u) * rows_per_item, side) - 1);
        flo[k] = (float)lo;
        fhi[k] = (float)hi;
        if (lo <= hi) live |= 1u << k;
        const MfBundle bd = bundles[k];
        const float fields[9] = {bd.u[0], bd.u[1], bd.u[2], bd.v[0], bd.v[1], bd.v[2],
                                 bd.jx, bd.jy, 1.0f / bd.h};
        for (int a = 0; a < 9; ++a) lane[a][k] = fields[a];
    }
    MfBundleLanes L;
    L.u0 = vload16(0, lane[0]);
    L.u1 = vload16(0, lane[1]);
    L.u2 = vload16(0, lane[2]);
    L.v0 = vload16(0, lane[3]);
    L.v1 = vload16(0, lane[4]);
    L.v2 = vload16(0, lane[5]);
    L.jx = vload16(0, lane[6]);
    L.jy = vload16(0, lane[7]);
    L.inv_h = vload16(0, lane[8]);
    L.flo = vload16(0, flo);
    L.fhi = vload16(0, fhi);
    const uint n_blocks = (n_tris + 15u) / 16u;
    uint group_mask = 0u;
    for (uint j = 0; j < n_blocks; ++j) {
        /* spheres[n_blocks + g] bounds blocks 16g .. 16g + 15 */
        if ((j & 15u) == 0u) {
            group_mask = mf_sphere_mask(spheres[n_blocks + j / 16u], &p, &L, margin, top) & live;
            if (group_mask == 0u) {
                j += 15u;
                continue;
            }
        }
        const uint block_mask = mf_sphere_mask(spheres[j], &p, &L, margin, top) & group_mask;
        if (block_mask == 0u) continue;
        float16 rx[3], ry[3], rz[3];
        for (int v = 0; v < 3; ++v) {
            rx[v] = vload16(j, soa + (3u * v + 0u) * stride) - p.centre[0];
            ry[v] = vload16(j, soa + (3u * v + 1u) * stride) - p.centre[1];
            rz[v] = vload16(j, soa + (3u * v + 2u) * stride) - p.centre[2];
        }
        for (uint w = block_mask; w != 0u; w &= w - 1u) {
            const uint k = 31u - clz(w & (0u - w));
            const MfBundle bd = bundles[k];
            const float inv_h = 1.0f / bd.h, m = margin * inv_h;
            float16 gx[3], gy[3];
            for (int v = 0; v < 3; ++v) {
                gx[v] = (rx[v] * bd.u[0] + ry[v] * bd.u[1] + rz[v] * bd.u[2] + p.radius) * inv_h - bd.jx;
                gy[v] = (rx[v] * bd.v[0] + ry[v] * bd.v[1] + rz[v] * bd.v[2] + p.radius) * inv_h - bd.jy;
            }
            const float16 x0 = fmax(fmin(gx[0], fmin(gx[1], gx[2])) - m, 0.0f);
            const float16 x1 = fmin(fmax(gx[0], fmax(gx[1], gx[2])) + m, top);
            const float16 y0 = fmax(fmin(gy[0], fmin(gy[1], gy[2])) - m, flo[k]);
            const float16 y1 = fmin(fmax(gy[0], fmax(gy[1], gy[2])) + m, fhi[k]);
            const float16 row0 = ceil(y0), row1 = floor(y1);
            uint mask = mf_lane_mask(islessequal(ceil(x0), floor(x1)) & islessequal(row0, row1));
            if (mask == 0u) continue;
            /* the lanes, addressable one by one */
            float lx[3][16], ly[3][16], lr0[16], lr1[16];
            for (int v = 0; v < 3; ++v) {
                vstore16(gx[v], 0, lx[v]);
                vstore16(gy[v], 0, ly[v]);
            }
            vstore16(row0, 0, lr0);
            vstore16(row1, 0, lr1);
            while (mask != 0u) {
                const uint low = mask & (0u - mask);
                mask ^= low;
                const uint lane = 31u - clz(low), t = 16u * j + lane;
                if (t >= n_tris) break;
                float v[3][3];
                for (int a = 0; a < 9; ++a) v[a / 3][a % 3] = soa[(uint)a * stride + t];
                const uint patch = as_uint(soa[9u * stride + t]);
                const float tx[3] = {lx[0][lane], lx[1][lane], lx[2][lane]};
                const float ty[3] = {ly[0][lane], ly[1][lane], ly[2][lane]};
                mf_rasterize(&p, first, n, &bd, b0 + k, v[0], v[1], v[2], patch, tx, ty, m,
                             (int)lr0[lane], (int)lr1[lane], 0, 0u, cap, hits, counts, 0u, 0, 0);
            }
        }
    }
}

/* Work-item (t, f): triangle tri_base + t (of one motion group) at frame f of the solve (frame
   index frame_base + f of the transform tables), against every bundle of the batch. The candidate
   lines come from the triangle moved to the world by forward[]; each is then tested in the
   group's own space, as the C++ reference does. Hits are appended to `out` through *n_out (zero
   before the launch); past `capacity` they are only counted, so the host grows the buffer and
   launches again. */
__kernel void intersect_bundles_dynamic(__constant MfLineParams* prm, ulong first, uint n,
                                        __global const MfBundle* bundles, uint n_bundles,
                                        __global const MfTriangle* tris, uint tri_base,
                                        uint n_tris, __global const MfAffine* forward,
                                        __global const MfAffine* inverse, uint frame_base,
                                        uint n_frames, float margin, uint capacity,
                                        __global MfFrameHit* out, volatile __global uint* n_out) {
    const uint t = get_global_id(0);
    const uint f = get_global_id(1);
    if (t >= n_tris || f >= n_frames) return;
    const MfLineParams p = *prm;
    __global const MfTriangle* tr = tris + tri_base + t;
    const float v0[3] = {tr->v0[0], tr->v0[1], tr->v0[2]};
    const float v1[3] = {tr->v1[0], tr->v1[1], tr->v1[2]};
    const float v2[3] = {tr->v2[0], tr->v2[1], tr->v2[2]};
    __global const MfAffine* fwd = forward + frame_base + f;
    float r0[3], r1[3], r2[3];
    mf_apply_affine(fwd, v0, 1.0f, r0);
    mf_apply_affine(fwd, v1, 1.0f, r1);
    mf_apply_affine(fwd, v2, 1.0f, r2);
    for (int k = 0; k < 3; ++k) {
        r0[k] -= p.centre[k];
        r1[k] -= p.centre[k];
        r2[k] -= p.centre[k];
    }
    const ulong b0 = first / ((ulong)p.bundle_side * p.bundle_side);
    for (uint k = 0; k < n_bundles; ++k) {
        const MfBundle bd = bundles[k];
        float gx[3], gy[3], m;
        int w0, w1;
        if (!mf_project_to_grid(r0, r1, r2, &bd, p.radius, margin, p.bundle_side, gx, gy, &m, &w0,
                                &w1))
            continue;
        mf_rasterize(&p, first, n, &bd, b0 + k, v0, v1, v2, tr->patch, gx, gy, m, w0, w1,
                     inverse + frame_base + f, f, 0u, 0, 0, capacity, out, n_out);
    }
}
