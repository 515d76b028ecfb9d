/* intersect_bundles.cl — parallel bundles: packets of bundles traverse a hierarchy together,
   a node's boxes projected onto each bundle's grid, and the triangles reached are rasterized onto
   the grids, so a bundle's many parallel lines share every traversal step. */
#include "shared/mflm_shared.h"
#include "shared/polygon_grid.h"

/* a cache hint for data soon needed (the host sets MF_CPU_PREFETCH for CPU devices) */
#ifdef MF_CPU_PREFETCH
#define MF_PREFETCH(p) __builtin_prefetch(p)
#else
#define MF_PREFETCH(p) prefetch((p), 64)
#endif

#include "shared/bundle_grid.clh"

/* A triangle tr (v0 v1 v2 in the traversed hierarchy's space; its patch words) rasterized
   onto bundle P's rows: its vertices projected by the grid map, every grid line of the batch
   within its bounds widened by m cells gets the reference's exact test (moved by inv into the
   group's space when inv is set), unless a 2D pretest puts the line's grid point clearly outside
   the projected triangle. A triangle whose bounds hold more than 64 grid points is walked row
   by row over its span (mf_row_span). */
inline __attribute__((always_inline)) void mf_raster_packet(
    const MfLineParams* p, MfPacketBundle* P, const float v0[3], const float v1[3],
    const float v2[3], __global const MfTriangle* tr, __global const uint* cells,
    __global const MfAffine* inv, uint frame, MfHitSink* sink) {
    const int side = (int)p->bundle_side;
    const float m = P->m;
    const float gx[3] = {v0[0] * P->ux[0] + v0[1] * P->ux[1] + v0[2] * P->ux[2] + P->ox,
                         v1[0] * P->ux[0] + v1[1] * P->ux[1] + v1[2] * P->ux[2] + P->ox,
                         v2[0] * P->ux[0] + v2[1] * P->ux[1] + v2[2] * P->ux[2] + P->ox};
    const float gy[3] = {v0[0] * P->vy[0] + v0[1] * P->vy[1] + v0[2] * P->vy[2] + P->oy,
                         v1[0] * P->vy[0] + v1[1] * P->vy[1] + v1[2] * P->vy[2] + P->oy,
                         v2[0] * P->vy[0] + v2[1] * P->vy[1] + v2[2] * P->vy[2] + P->oy};
    const float gx_lo = fmin(gx[0], fmin(gx[1], gx[2])), gx_hi = fmax(gx[0], fmax(gx[1], gx[2]));
    const float gy_lo = fmin(gy[0], fmin(gy[1], gy[2])), gy_hi = fmax(gy[0], fmax(gy[1], gy[2]));
    const int x0 = max(mf_grid_ceil(gx_lo - m), 0), x1 = min(mf_grid_floor(gx_hi + m), side - 1);
    const int y0 = max(mf_grid_ceil(gy_lo - m), P->own0), y1 = min(mf_grid_floor(gy_hi + m), P->own1);
    if (x0 > x1 || y0 > y1) return;
    const int small = (x1 - x0 + 1) * (y1 - y0 + 1) <= 64;
    /* The edge functions of the projected triangle: a grid point outside an edge by more than
       tol (on either winding) skips the exact test; a point near every edge (a triangle seen
       edge-on) always gets it. Moving a vertex or the point by d changes an edge function by at
       most d times three times the triangle's extent W + H, and rounding moves them by far less
       than the margin m, so tol = 3 m (W + H) never drops a hit. */
    const float ex[3] = {gx[1] - gx[0], gx[2] - gx[1], gx[0] - gx[2]};
    const float ey[3] = {gy[1] - gy[0], gy[2] - gy[1], gy[0] - gy[2]};
    const float tol = 3.0f * m * (gx_hi - gx_lo + gy_hi - gy_lo);
    for (int row = y0; row <= y1; ++row) {
        int c0 = x0, c1 = x1;
        if (!small && !mf_row_span(gx, gy, (float)row, m, (uint)side, &c0, &c1)) continue;
        const float fy = (float)row;
        const float r0 = (fy - gy[0]) * ex[0], r1 = (fy - gy[1]) * ex[1], r2 = (fy - gy[2]) * ex[2];
        const int cell_row = row * side;
        c0 = max(c0, P->cell_lo - cell_row);
        c1 = min(c1, P->cell_hi - 1 - cell_row);
        int col = c0;
        /* a long span (a large triangle): eight columns at a time */
        for (; col + 7 <= c1; col += 8) {
            const float8 fx = convert_float8((int8)(col) + (int8)(0, 1, 2, 3, 4, 5, 6, 7));
            const float8 e0 = (fx - gx[0]) * ey[0] - r0;
            const float8 e1 = (fx - gx[1]) * ey[1] - r1;
            const float8 e2 = (fx - gx[2]) * ey[2] - r2;
            const int8 pass = (isgreaterequal(e0, -tol) & isgreaterequal(e1, -tol) & isgreaterequal(e2, -tol)) |
                              (islessequal(e0, tol) & islessequal(e1, tol) & islessequal(e2, tol));
            if (!any(pass)) continue;
            /* mf_bundle_cell_line for each column, then (a motion group) mf_apply_affine */
            const float8 x = (fx + P->bd.jx) * P->bd.h - p->radius;
            const float y = ((float)row + P->bd.jy) * P->bd.h - p->radius;
            float8 o[3];
            for (int k = 0; k < 3; ++k)
                o[k] = (p->centre[k] + (x * P->bd.u[k] + y * P->bd.v[k])) - p->radius * P->bd.d[k];
            if (inv) {
                float8 q[3];
                for (int r = 0; r < 3; ++r)
                    q[r] = inv->m[4 * r + 0] * o[0] + inv->m[4 * r + 1] * o[1] +
                           inv->m[4 * r + 2] * o[2] + inv->m[4 * r + 3] * 1.0f;
                o[0] = q[0];
                o[1] = q[1];
                o[2] = q[2];
            }
            float8 th8, ev8, ew8, det8;
            int8 front8;
            const int8 hit = pass & mf_intersect_triangle8(&P->lp, v0, v1, v2, o, &th8, &front8, &ev8, &ew8, &det8);
            if (!any(hit)) continue;
            float th_l[8], ev_l[8], ew_l[8], det_l[8];
            int front_l[8], hit_l[8];
            vstore8(th8, 0, th_l);
            vstore8(front8, 0, front_l);
            vstore8(hit, 0, hit_l);
            vstore8(ev8, 0, ev_l);
            vstore8(ew8, 0, ew_l);
            vstore8(det8, 0, det_l);
            for (int l = 0; l < 8; ++l) {
                if (!hit_l[l]) continue;
                const float bary[2] = {ev_l[l] / det_l[l], ew_l[l] / det_l[l]};
                mf_sink_hit(sink, inv != 0, (uint)(P->shift + (long)(cell_row + col + l)), frame,
                            th_l[l], mf_grid_patch(tr->patch, cells, bary) | (front_l[l] ? MF_FRONT_BIT : 0u));
            }
        }
        for (; col <= c1; ++col) {
            const float fx = (float)col;
            const float e0 = (fx - gx[0]) * ey[0] - r0;
            const float e1 = (fx - gx[1]) * ey[1] - r1;
            const float e2 = (fx - gx[2]) * ey[2] - r2;
            const int inside_pos = e0 >= -tol && e1 >= -tol && e2 >= -tol;
            const int inside_neg = e0 <= tol && e1 <= tol && e2 <= tol;
            if (!inside_pos && !inside_neg) continue;
            const MfLine line = mf_bundle_cell_line(p, &P->bd, (uint)row, (uint)col);
            if (inv) {
                mf_apply_affine(inv, line.o, 1.0f, P->lp.o);
            } else {
                P->lp.o[0] = line.o[0];
                P->lp.o[1] = line.o[1];
                P->lp.o[2] = line.o[2];
            }
            float th, bary[2];
            int front;
            if (!mf_intersect_triangle(&P->lp, v0, v1, v2, &th, &front, bary)) continue;
            mf_sink_hit(sink, inv != 0, (uint)(P->shift + (long)(cell_row + col)), frame, th,
                        mf_grid_patch(tr->patch, cells, bary) | (front ? MF_FRONT_BIT : 0u));
        }
    }
}

/* The hierarchy nodes/tris traversed once for the packet pk (bundles `live`, as bits): a node is
   visited with the set of bundles whose grids may meet it, each of its children is tested
   against each of them (the child's box projected onto the bundle's grid, widened by the margin,
   must hold a grid point of the owned rows) and entered with the bundles that passed; a leaf's
   triangle is read once and rasterized onto each (mf_raster_packet). The node is fetched once
   for all the bundles that visit it. */
#define MF_PACKET 64
#define MF_GRID_STACK 256
#define MF_LEAF_QUEUE 24
inline __attribute__((always_inline)) void mf_traverse_packet(
    const MfLineParams* p, MfPacketBundle* pk, ulong live, __global const MfWideNode* nodes,
    __global const MfTriangle* tris, __global const uint* cells, __global const MfAffine* inv, uint frame,
    MfHitSink* sink) {
    uint stack_node[MF_GRID_STACK];
    ulong stack_mask[MF_GRID_STACK];
    int sp = 0;
    uint node = 0u;
    ulong mask = live;
    uint queue_first[MF_LEAF_QUEUE], queue_count[MF_LEAF_QUEUE], nq = 0u;
    ulong queue_mask[MF_LEAF_QUEUE];
    for (;;) {
        __global const MfWideNode* nd = nodes + node;
        const float8 lx = vload8(0, nd->lo_x), ly = vload8(0, nd->lo_y), lz = vload8(0, nd->lo_z);
        const float8 hx = vload8(0, nd->hi_x), hy = vload8(0, nd->hi_y), hz = vload8(0, nd->hi_z);
        const float8 cx = (lx + hx) * 0.5f, cy = (ly + hy) * 0.5f, cz = (lz + hz) * 0.5f;
        const float8 ex = (hx - lx) * 0.5f, ey = (hy - ly) * 0.5f, ez = (hz - lz) * 0.5f;
        /* per child, the bundles that meet it (bit j: bundle j of the packet); the tests run on
           coordinates shifted by +4 cells, so that truncation is floor for every box that
           reaches the grid */
        ulong8 met = (ulong8)(0);
        for (ulong w = mask; w != 0ul; w &= w - 1ul) {
            const uint j = (uint)(63 - clz(w & (0ul - w)));
            const MfPacketBundle* P = &pk[j];
            /* fused multiply-adds: these bounds only select candidates (the margin covers
               any rounding), so they need not match the reference's arithmetic */
            const float8 gx = mad(cx, P->ux[0], mad(cy, P->ux[1], mad(cz, P->ux[2], (float8)(P->ox + 4.0f))));
            const float8 rx = mad(ex, P->ax[0], mad(ey, P->ax[1], mad(ez, P->ax[2], (float8)(P->m))));
            const float8 gy = mad(cx, P->vy[0], mad(cy, P->vy[1], mad(cz, P->vy[2], (float8)(P->oy + 4.0f))));
            const float8 ry = mad(ex, P->ay[0], mad(ey, P->ay[1], mad(ez, P->ay[2], (float8)(P->m))));
            const float8 x0 = gx - rx, x1 = convert_float8(convert_int8(gx + rx));
            const float8 y0 = gy - ry, y1 = convert_float8(convert_int8(gy + ry));
            /* [x0, x1] holds an integer (x1 is the floor of the interval's end; a box in the
               sphere projects inside the grid's columns, so they need no check) and [y0, y1]
               one of the owned rows; NaN compares false */
            const int8 in = isgreaterequal(x1, x0) & isgreaterequal(y1, y0) &
                            isgreaterequal(y1, (float8)((float)P->own0 + 4.0f)) &
                            islessequal(y0, (float8)((float)P->own1 + 4.0f));
            met |= as_ulong8(convert_long8(in)) & (ulong8)(1ul << j);
        }
        /* empty children: their far-away boxes may still project anywhere */
        met &= as_ulong8(convert_long8(vload8(0, nd->child) != (uint8)(MF_NO_CHILD)));
        ulong per_child[8];
        vstore8(met, 0, per_child);
        const ulong todo = as_ulong(convert_uchar8(met != (ulong8)(0)) & (uchar8)(1));
        /* inner children: the first met is visited next, the others pushed, each fetch asked
           for now; leaves: queued with their bundles, their triangles asked for, and
           rasterized MF_LEAF_QUEUE - 8 or more at a time, so the fetches have landed by then */
        uint next = MF_NO_CHILD;
        ulong next_mask = 0ul;
        for (ulong w = todo; w != 0ul; w &= w - 1ul) {
            const uint k = (uint)(63 - clz(w & (0ul - w))) >> 3;
            const uint child = nd->child[k];
            if (nd->count[k] != 0u) {
                MF_PREFETCH((__global const char*)(tris + child));
                queue_first[nq] = child;
                queue_count[nq] = nd->count[k];
                queue_mask[nq] = per_child[k];
                ++nq;
                continue;
            }
            __global const char* at = (__global const char*)(nodes + child);
            MF_PREFETCH(at);
            MF_PREFETCH(at + 64);
            MF_PREFETCH(at + 128);
            MF_PREFETCH(at + 192);
            if (next == MF_NO_CHILD) {
                next = child;
                next_mask = per_child[k];
            } else {
                stack_node[sp] = child;
                stack_mask[sp] = per_child[k];
                ++sp;
            }
        }
        const int last = next == MF_NO_CHILD && sp == 0;
        if (nq > MF_LEAF_QUEUE - 8 || last) {
            for (uint e = 0; e < nq; ++e) {
                for (uint t = 0; t < queue_count[e]; ++t) {
                    __global const MfTriangle* tr = tris + queue_first[e] + t;
                    const float v0[3] = {tr->v0[0], tr->v0[1], tr->v0[2]};
                    const float v1[3] = {tr->v1[0], tr->v1[1], tr->v1[2]};
                    const float v2[3] = {tr->v2[0], tr->v2[1], tr->v2[2]};
                    for (ulong w = queue_mask[e]; w != 0ul; w &= w - 1ul) {
                        const uint j = (uint)(63 - clz(w & (0ul - w)));
                        mf_raster_packet(p, &pk[j], v0, v1, v2, tr, cells, inv, frame, sink);
                    }
                }
            }
            nq = 0u;
        }
        if (next == MF_NO_CHILD) {
            if (sp == 0) break;
            --sp;
            next = stack_node[sp];
            next_mask = stack_mask[sp];
        }
        node = next;
        mask = next_mask;
    }
}

/* Work-item (q, c): rows [q * rows_per_item, (q + 1) * rows_per_item) of a packet of up to 64
   bundles, bundles [c * bundles_per_item, (c + 1) * bundles_per_item) of the batch (bundles[k]
   is bundle first / M^2 + k), against the static scene: the rows' lines are parallel, so the
   hierarchy is traversed once for all of them, and once for the whole packet
   (mf_traverse_packet). Hits go, in the order found, to the work-item's own region of `out`
   (region_cap of them, as MfFrameHit with the line's slot in the batch and frame 0; the host
   sorts them into lists), and n_out[item] gets their true number: a region that overflowed is
   grown by the host and the launch repeated. */
__kernel void intersect_bundles_static(__constant MfLineParams* prm, ulong first, uint n,
                                       __global const MfBundle* bundles, uint n_bundles,
                                       uint bundles_per_item, uint rows_per_item,
                                       __global const MfWideNode* nodes,
                                       __global const MfTriangle* tris, __global const uint* cells,
                                       float margin,
                                       uint region_cap, __global MfFrameHit* out,
                                       __global uint* n_out) {
    const uint q = get_global_id(0), c = get_global_id(1);
    const size_t item = (size_t)c * get_global_size(0) + q;
    const MfLineParams p = *prm;
    const uint side = p.bundle_side;
    const uint k0 = c * bundles_per_item;
    if (k0 >= n_bundles || q * rows_per_item >= side) {
        n_out[item] = 0u;
        return;
    }
    const uint nb = min(min(bundles_per_item, (uint)MF_PACKET), n_bundles - k0);
    const ulong b0 = first / ((ulong)side * side) + k0;
    const int row_lo = (int)(q * rows_per_item), row_hi = (int)min((q + 1u) * rows_per_item, side) - 1;
    MfPacketBundle pk[MF_PACKET];
    ulong live = 0ul;
    for (uint j = 0; j < nb; ++j) {
        const MfBundle bd = bundles[k0 + j];
        if (mf_packet_bundle(&pk[j], &p, &bd, first, n, b0 + j, row_lo, row_hi, margin, 0, 0))
            live |= 1ul << j;
    }
    MfHitSink sink;
    sink.region = out + item * region_cap;
    sink.region_cap = region_cap;
    sink.n_region = 0u;
    sink.out = 0;
    sink.n_out = 0;
    sink.capacity = 0u;
    sink.n_pending = 0u;
    if (live != 0ul) mf_traverse_packet(&p, pk, live, nodes, tris, cells, 0, 0u, &sink);
    n_out[item] = sink.n_region;
}

/* Work-item (c, f): a packet of up to 64 bundles, bundles [c * bundles_per_item, ...) of the
   batch, against one motion group (its hierarchy from nodes[node_base] over tris[tri_base ...]
   and its table from cells[cell_base],
   in its own space) at frame f
   of the solve (frame index frame_base + f of the transform tables): the group's hierarchy is
   traversed once for the packet, each bundle's grid composed with the frame's forward
   transform, and each candidate line moved into the group's space by the inverse for the
   reference's exact test, as the C++ reference does. The cost is the group's own coverage of
   the grids. Hits are appended to `out` through *n_out (zero before the launch); past
   `capacity` they are only counted, so the host grows the buffer and launches again. */
__kernel void intersect_bundles_dynamic(__constant MfLineParams* prm, ulong first, uint n,
                                        __global const MfBundle* bundles, uint n_bundles,
                                        uint bundles_per_item, __global const MfWideNode* nodes,
                                        uint node_base, __global const MfTriangle* tris,
                                        uint tri_base, __global const uint* cells, uint cell_base, __global const MfAffine* forward,
                                        __global const MfAffine* inverse, uint frame_base,
                                        uint n_frames, float margin, uint capacity,
                                        __global MfFrameHit* out, volatile __global uint* n_out) {
    const uint c = get_global_id(0), f = get_global_id(1);
    const MfLineParams p = *prm;
    const uint side = p.bundle_side;
    const uint k0 = c * bundles_per_item;
    if (k0 >= n_bundles || f >= n_frames) return;
    const uint nb = min(min(bundles_per_item, (uint)MF_PACKET), n_bundles - k0);
    const ulong b0 = first / ((ulong)side * side) + k0;
    __global const MfAffine* fwd = forward + frame_base + f;
    __global const MfAffine* inv = inverse + frame_base + f;
    MfPacketBundle pk[MF_PACKET];
    ulong live = 0ul;
    for (uint j = 0; j < nb; ++j) {
        const MfBundle bd = bundles[k0 + j];
        if (mf_packet_bundle(&pk[j], &p, &bd, first, n, b0 + j, 0, (int)side - 1, margin, fwd, inv))
            live |= 1ul << j;
    }
    MfHitSink sink;
    sink.region = 0;
    sink.region_cap = 0u;
    sink.n_region = 0u;
    sink.out = out;
    sink.n_out = n_out;
    sink.capacity = capacity;
    sink.n_pending = 0u;
    if (live != 0ul)
        mf_traverse_packet(&p, pk, live, nodes + node_base, tris + tri_base, cells + cell_base, inv, f, &sink);
    mf_sink_flush(&sink);
}
