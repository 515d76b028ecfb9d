/* mflm_shared.h — data shapes and arithmetic compiled both as OpenCL C and as C++ (one source of truth). */
#ifndef MFLM_SHARED_H
#define MFLM_SHARED_H

/* The kernels and the C++ reference must agree bit for bit: no FMA contraction on either side
   (the host target builds with -ffp-contract=off), and every function here uses the same
   operation order on both sides. */
#ifdef __OPENCL_VERSION__
#pragma OPENCL FP_CONTRACT OFF
/* the kernels read a vector of eight lane masks as the bytes of one ulong, lane k byte k */
#ifndef __ENDIAN_LITTLE__
#error "mflm's kernels need a little-endian OpenCL device"
#endif
typedef uint mf_u32;
typedef ulong mf_u64;
#define MF_INLINE inline
/* for the tests of the rasterizer's inner loop: a call there spills the line to memory */
#define MF_HOT inline __attribute__((always_inline))
#define MF_GLOBAL __global
#define MF_CONST __constant
#define MF_SQRT(x) sqrt(x)
#else
#include <cmath>
#include <cstdint>
typedef std::uint32_t mf_u32;
typedef std::uint64_t mf_u64;
#define MF_INLINE inline
#define MF_HOT inline
#define MF_GLOBAL
#define MF_CONST
#define MF_SQRT(x) std::sqrt(x)
namespace mflm {
#endif

/* ---------------------------------------------------------------------------------------------
   Layouts shared by host and kernels. No float3 (16 bytes on both sides): plain float fields. */

/* A BVH node: bounds, then either two children (count == 0: child_or_first is the left child,
   the right child follows at child_or_first + 1) or a leaf of `count` triangles from
   child_or_first. */
typedef struct {
    float bmin[3];
    mf_u32 child_or_first;
    float bmax[3];
    mf_u32 count;
} MfBvhNode;

/* A node of the 8-wide hierarchy the kernels traverse (made from the binary one by widen_bvh):
   eight child boxes side by side per coordinate, so one SIMD step tests them all. A child is an
   inner node (count 0, child = its node index), a leaf (count triangles from child) or empty
   (child = MF_NO_CHILD), whose box lies at MF_FAR_BOX on every axis: beyond any segment in the
   scene's sphere, so the slab test never meets it and traversal needs no check. */
#define MF_WIDTH 8
#define MF_NO_CHILD 0xffffffffu
#define MF_FAR_BOX 3.0e38f
typedef struct {
    float lo_x[MF_WIDTH];
    float lo_y[MF_WIDTH];
    float lo_z[MF_WIDTH];
    float hi_x[MF_WIDTH];
    float hi_y[MF_WIDTH];
    float hi_z[MF_WIDTH];
    mf_u32 child[MF_WIDTH];
    mf_u32 count[MF_WIDTH];
} MfWideNode;

/* A triangle the hierarchies hold: a patch's own triangle (every hit is on patch `patch`), or,
   with MF_GRID_BIT, one of a polygon's one or two triangles when the polygon is cut into a regular
   grid of patches: `patch` then indexes its grid record in its hierarchy's table, and a hit's
   place in the polygon gives its patch (mf_grid_patch), so the hierarchy grows with the polygons,
   not the patches. */
typedef struct {
    float v0[3];
    float v1[3];
    float v2[3];
    mf_u32 patch;
} MfTriangle;
#define MF_GRID_BIT 0x80000000u

/* A grid record, five words of a hierarchy's table: the grid's first patch, the grid
   word, a quad's shape (c2 = c0 + (1 + s0) (c1 - c0) + (1 + s1) (c3 - c0), the floats' bits; 0, 0:
   a parallelogram) and its cell table's index (MF_NO_CELLS: no cell cut).
   The grid word: cuts along u (bits 0-13) and v (14-27), the kind (28-29) and the swap bit (30).
   A triangle polygon (a, b, c) cut n times is the triangle itself, u along a->b and v along a->c;
   a convex quad (c0, c1, c2, c3) cut nu x nv on its bilinear map (u along c0->c1, v along c0->c3)
   is its two triangles (c0, c1, c2) and (c0, c2, c3). A triangle wound the other way (a back
   side, a mirroring transform) has its v1 and v2 swapped and the swap bit set. Every index in a
   table is the table's own (a motion group's from its MfMotionGroup::cell_base). */
#define MF_GRID_CUTS_MAX 4096u /* (more: float places a hit to worse than 1e-3 of a cut piece) */
#define MF_GRID_TRIANGLE 1u
#define MF_GRID_QUAD_LOW 2u
#define MF_GRID_QUAD_HIGH 3u
#define MF_GRID_SWAP 0x40000000u
/* A cell table: a header word (MF_CELLS_MIRRORED: the patches' corners run the other way, a
   mirroring transform, so their pieces' axes are swapped), then an entry per cell, `cells`
   pointing at the first. An entry is the cell's patch (less the grid's first) or, with
   MF_CELL_NODE, the table index of the four entries of its midpoint cut (contact_refine.cpp's
   order: a quad's pieces at (u, v) low-low, high-low, high-high, low-high; a triangle's at its
   corners a, b, c, then the middle one), each again a patch or a cut. */
#define MF_NO_CELLS 0xffffffffu
#define MF_CELL_NODE 0x80000000u
#define MF_CELLS_MIRRORED 1u

/* One hit of a global line: the line parameter t, and the patch id with bit 31 set when the line
   meets the patch's front (n.d < 0). */
typedef struct {
    float t;
    mf_u32 patch_side;
} MfHit;

#define MF_FRONT_BIT 0x80000000u
#define MF_PATCH_MASK 0x7fffffffu

/* A global line: origin o and direction d, the line is o + t d for t in [0, 1] between the two
   points on the bounding sphere. */
typedef struct {
    float o[3];
    float d[3];
} MfLine;

/* Parameters of line generation: the bounding sphere and the box every line must meet, and the
   construction: bundle_side 0 = lines through two uniform points on the sphere (mf_global_line);
   M > 0 = parallel bundles of M x M lines (mf_bundle_line). */
typedef struct {
    float centre[3];
    float radius;
    float box_min[3];
    mf_u32 seed_lo;
    float box_max[3];
    mf_u32 seed_hi;
    mf_u32 bundle_side;
    mf_u32 pad[3];
} MfLineParams;

/* One parallel bundle (the paper's second construction): a uniform direction d, an orthonormal
   basis (u, v) of the plane across it, and a square grid of M x M lines over the sphere's disk,
   cell size h = 2R / M, shifted by (jx, jy) cells, a uniform offset in [0, 1)^2. */
typedef struct {
    float d[3];
    float u[3];
    float v[3];
    float jx, jy;
    float h;
} MfBundle;

/* A hit of a line with a moving object at one frame, appended by a kernel: `slot` is the line's
   index within the batch (bundles) or the task's within the launch (intersect_dynamic). With
   MF_OVERFLOW_SLOT set in `slot`, the frame had more hits than the kernel keeps: hit.patch_side
   holds how many, and the host redoes them. */
typedef struct {
    mf_u32 slot;
    mf_u32 frame;
    MfHit hit;
} MfFrameHit;
#define MF_OVERFLOW_SLOT 0x80000000u
/* use_given of the intersection kernels: global lines (0), given rays met at every frame (1),
   given rays each met at its own frame of the pass only, given_frame[ray] (MF_EVERY_FRAME: all) */
#define MF_GIVEN_AT_EVERY_FRAME 1u
#define MF_GIVEN_EACH_AT_ITS_FRAME 2u
#define MF_EVERY_FRAME 0xffffffffu
/* Along a line (its chord t in [0, 1]): hits closer than MF_COINCIDENT_T are one place, and a
   ray's hit closer than MF_SOURCE_T to its start is its source (kCoincidentT, past() on the host) */
#define MF_COINCIDENT_T 1e-6f
#define MF_SOURCE_T 1e-6f
/* the patch a given ray leaves when it leaves none (a punctual light) */
#define MF_NO_SOURCE 0xffffffffu
/* hits a work-item of intersect_dynamic gathers before appending them: at least the cap it is
   given (kDynamicCap), so one frame's hits always fit */
#define MF_DYN_PENDING 32

/* An affine transform, rows of a 3x4 matrix. */
typedef struct {
    float m[12];
} MfAffine;

/* Frames whose boxes are joined into one (a block's box at index block_base + frame / MF_FRAME_BLOCK
   of the group's frames): a line that misses it skips the block's frame tests. */
#define MF_FRAME_BLOCK 8u

/* A motion group as the kernels see it: its local BVH and triangles, and its per-frame inverse
   transforms and world boxes (frame f of a pass starting at frame_offset at index
   frame_base + frame_offset + f) and blocks of them (MF_FRAME_BLOCK). A deforming mesh is
   a group per frame (state) of the range, each met at that frame only (only_frame; MF_EVERY_FRAME: a
   rigid group, met at every frame); its groups share one frame_base and block_base: the node's
   transforms and, at frame f, the box of frame f's shape (a block's box joins its frames' shapes:
   a looser cull for each group, the exact frame box tested after it). */
typedef struct {
    mf_u32 node_base;
    mf_u32 tri_base;
    mf_u32 frame_base;
    mf_u32 only_frame;
    float vol_min[3]; /* motion volume: the world box over every frame */
    mf_u32 cell_base; /* its table (grid records, cell tables) in the concatenated tables */
    float vol_max[3];
    mf_u32 block_base; /* its blocks' boxes in the concatenated table */
} MfMotionGroup;

/* Work item of the dynamic kernel: a line of the batch (index within the batch) and one motion
   group whose motion volume it crosses. */
typedef struct {
    mf_u32 line;
    mf_u32 group;
} MfDynamicTask;

#define MF_BVH_STACK 64

/* ---------------------------------------------------------------------------------------------
   Philox4x32-10 (Salmon et al. 2011): a counter-based generator, so line i is the same whatever
   the batch, device or thread that makes it. */

MF_INLINE mf_u32 mf_mulhi(mf_u32 a, mf_u32 b) {
    return (mf_u32)(((mf_u64)a * (mf_u64)b) >> 32);
}

MF_INLINE void mf_philox4x32(mf_u32 c[4], mf_u32 k0, mf_u32 k1) {
    for (int r = 0; r < 10; ++r) {
        mf_u32 hi0 = mf_mulhi(0xD2511F53u, c[0]);
        mf_u32 lo0 = 0xD2511F53u * c[0];
        mf_u32 hi1 = mf_mulhi(0xCD9E8D57u, c[2]);
        mf_u32 lo1 = 0xCD9E8D57u * c[2];
        mf_u32 n0 = hi1 ^ c[1] ^ k0;
        mf_u32 n2 = hi0 ^ c[3] ^ k1;
        c[0] = n0;
        c[1] = lo1;
        c[2] = n2;
        c[3] = lo0;
        k0 += 0x9E3779B9u;
        k1 += 0xBB67AE85u;
    }
}

/* A stream of uniforms for one line: block b of line `index` is Philox(index, b, stream). */
typedef struct {
    mf_u32 buf[4];
    mf_u32 used;
    mf_u32 block;
    mf_u32 index_lo, index_hi, stream;
    mf_u32 k0, k1;
} MfRandom;

MF_INLINE void mf_random_init(MfRandom* r, mf_u64 index, mf_u32 stream, mf_u32 k0, mf_u32 k1) {
    r->used = 4;
    r->block = 0;
    r->index_lo = (mf_u32)(index & 0xffffffffu);
    r->index_hi = (mf_u32)(index >> 32);
    r->stream = stream;
    r->k0 = k0;
    r->k1 = k1;
}

/* Uniform in [0, 1) with 24 random bits: exact in float. */
MF_INLINE float mf_random_uniform(MfRandom* r) {
    if (r->used == 4) {
        r->buf[0] = r->index_lo;
        r->buf[1] = r->index_hi;
        r->buf[2] = r->block;
        r->buf[3] = r->stream;
        mf_philox4x32(r->buf, r->k0, r->k1);
        r->block += 1u;
        r->used = 0;
    }
    mf_u32 u = r->buf[r->used];
    r->used += 1u;
    return (float)(u >> 8) * (1.0f / 16777216.0f);
}

/* A uniform point on the unit sphere by Marsaglia's method: only +, *, sqrt, so both sides agree
   exactly. */
MF_INLINE void mf_random_sphere(MfRandom* r, float p[3]) {
    for (;;) {
        float x1 = 2.0f * mf_random_uniform(r) - 1.0f;
        float x2 = 2.0f * mf_random_uniform(r) - 1.0f;
        float s = x1 * x1 + x2 * x2;
        if (s < 1.0f) {
            float q = 2.0f * MF_SQRT(1.0f - s);
            p[0] = x1 * q;
            p[1] = x2 * q;
            p[2] = 1.0f - 2.0f * s;
            return;
        }
    }
}

/* Does the segment o + t d, t in [0,1], meet the box? Slab test written without division. */
MF_INLINE int mf_segment_meets_box(const float o[3], const float d[3], const float bmin[3],
                                   const float bmax[3]) {
    float t0 = 0.0f, t1 = 1.0f;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0f) {
            if (o[a] < bmin[a] || o[a] > bmax[a]) return 0;
            continue;
        }
        float inv = 1.0f / d[a];
        float ta = (bmin[a] - o[a]) * inv;
        float tb = (bmax[a] - o[a]) * inv;
        if (ta > tb) {
            float tmp = ta;
            ta = tb;
            tb = tmp;
        }
        t0 = ta > t0 ? ta : t0;
        t1 = tb < t1 ? tb : t1;
        if (t0 > t1) return 0;
    }
    return 1;
}

/* Global line `index`: two uniform points on the bounding sphere, redrawn until the chord meets
   the scene's box (all frames). Lines restricted to those meeting a convex body K keep the uniform
   density; a flat patch of area a is then crossed N * 2a / S(K) times on average. */
MF_INLINE MfLine mf_global_line(const MfLineParams* prm, mf_u64 index) {
    MfRandom r;
    mf_random_init(&r, index, 0u, prm->seed_lo, prm->seed_hi);
    MfLine line;
    for (;;) {
        float a[3], b[3];
        mf_random_sphere(&r, a);
        mf_random_sphere(&r, b);
        for (int k = 0; k < 3; ++k) {
            line.o[k] = prm->centre[k] + prm->radius * a[k];
            line.d[k] = (prm->centre[k] + prm->radius * b[k]) - line.o[k];
        }
        if (mf_segment_meets_box(line.o, line.d, prm->box_min, prm->box_max)) return line;
    }
}


/* (A bundle's direction and grid, and line `index` of either construction, are made by the host:
   host/engine/line_constructions.h.) */

/* The line of cell (row, col) of bundle b: it crosses the grid plane (through the sphere's
   centre) at x = (col + jx) h - R, y = (row + jy) h - R, and runs from -R to +R along d, so
   every point of the sphere on it lies on the segment. Cells outside the disk give lines that
   miss the sphere: empty lines, never hit. */
MF_HOT MfLine mf_bundle_cell_line(const MfLineParams* prm, const MfBundle* b, mf_u32 row,
                                     mf_u32 col) {
    const float x = ((float)col + b->jx) * b->h - prm->radius;
    const float y = ((float)row + b->jy) * b->h - prm->radius;
    MfLine line;
    for (int k = 0; k < 3; ++k) {
        line.o[k] = prm->centre[k] + (x * b->u[k] + y * b->v[k]) - prm->radius * b->d[k];
        line.d[k] = (2.0f * prm->radius) * b->d[k];
    }
    return line;
}


/* ---------------------------------------------------------------------------------------------
   Watertight line/triangle test (Woop, Benthin, Wald 2013) with a top-left ownership rule, so a
   line through a shared edge or vertex of consistently wound triangles hits exactly one of them. */

typedef struct {
    int kx, ky, kz;
    float sx, sy, sz;
    float o[3];
} MfLinePrep;

MF_INLINE MfLinePrep mf_prepare_line(const float o[3], const float d[3]) {
    MfLinePrep p;
    float ax = d[0] < 0.0f ? -d[0] : d[0];
    float ay = d[1] < 0.0f ? -d[1] : d[1];
    float az = d[2] < 0.0f ? -d[2] : d[2];
    int kz = 2;
    if (ax >= ay && ax >= az) kz = 0;
    else if (ay >= az) kz = 1;
    int kx = kz == 2 ? 0 : kz + 1;
    int ky = kx == 2 ? 0 : kx + 1;
    if (d[kz] < 0.0f) {
        int tmp = kx;
        kx = ky;
        ky = tmp;
    }
    p.kx = kx;
    p.ky = ky;
    p.kz = kz;
    p.sx = d[kx] / d[kz];
    p.sy = d[ky] / d[kz];
    p.sz = 1.0f / d[kz];
    p.o[0] = o[0];
    p.o[1] = o[1];
    p.o[2] = o[2];
    return p;
}

/* Ownership of a boundary case: the edge (ex, ey), oriented so the inside is where the edge
   functions are positive, owns its points when it is a "top" or "left" edge. Two triangles that
   share an edge traverse it in opposite directions, so exactly one owns it. */
MF_HOT int mf_edge_owns(float ex, float ey) {
    return ey < 0.0f || (ey == 0.0f && ex > 0.0f);
}

/* Returns 1 and fills *t (line parameter), *front (the line meets the side the triangle's
   counter-clockwise winding faces) and bary (the hit's weights of v1 and v2) on a hit. */
MF_HOT int mf_intersect_triangle(const MfLinePrep* p, const float v0[3], const float v1[3],
                                    const float v2[3], float* t, int* front, float bary[2]) {
    float ax = v0[p->kx] - p->o[p->kx], ay = v0[p->ky] - p->o[p->ky], az = v0[p->kz] - p->o[p->kz];
    float bx = v1[p->kx] - p->o[p->kx], by = v1[p->ky] - p->o[p->ky], bz = v1[p->kz] - p->o[p->kz];
    float cx = v2[p->kx] - p->o[p->kx], cy = v2[p->ky] - p->o[p->ky], cz = v2[p->kz] - p->o[p->kz];
    ax = ax - p->sx * az;
    ay = ay - p->sy * az;
    bx = bx - p->sx * bz;
    by = by - p->sy * bz;
    cx = cx - p->sx * cz;
    cy = cy - p->sy * cz;
    float u = cx * by - cy * bx; /* edge v1 -> v2 */
    float v = ax * cy - ay * cx; /* edge v2 -> v0 */
    float w = bx * ay - by * ax; /* edge v0 -> v1 */
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return 0;
    float det = u + v + w;
    if (det == 0.0f) return 0;
    float sg = det > 0.0f ? 1.0f : -1.0f;
    if (u == 0.0f && !mf_edge_owns(sg * (cx - bx), sg * (cy - by))) return 0;
    if (v == 0.0f && !mf_edge_owns(sg * (ax - cx), sg * (ay - cy))) return 0;
    if (w == 0.0f && !mf_edge_owns(sg * (bx - ax), sg * (by - ay))) return 0;
    az = p->sz * az;
    bz = p->sz * bz;
    cz = p->sz * cz;
    float tt = u * az + v * bz + w * cz;
    /* accept 0 <= tt/det <= 1 without dividing */
    if (det > 0.0f) {
        if (tt < 0.0f || tt > det) return 0;
    } else {
        if (tt > 0.0f || tt < det) return 0;
    }
    *t = tt / det;
    bary[0] = v / det;
    bary[1] = w / det;
    /* The shear keeps handedness, so the sign of det is the side of the triangle met: det > 0
       when the line runs against the counter-clockwise normal (tests pin this down). */
    *front = det > 0.0f;
    return 1;
}

/* Slab test of the part t in [0, t_max] of the segment against a node's box. The interval is
   widened by a few ulps (Ize 2013, "Robust BVH ray traversal") so a hit on a face lying in a box
   plane is never culled. A segment parallel to an axis's slab planes and lying in one of them
   (a zero direction component and the origin on the plane: 0 x inf, NaN) is inside that slab:
   the axis does not bound it. */
MF_INLINE int mf_line_part_meets_node(const float o[3], const float inv_d[3], const MF_GLOBAL float* bmin,
                                      const MF_GLOBAL float* bmax, float t_max) {
    float t0 = 0.0f, t1 = t_max;
    for (int a = 0; a < 3; ++a) {
        float ta = (bmin[a] - o[a]) * inv_d[a];
        float tb = (bmax[a] - o[a]) * inv_d[a];
        float lo = ta < tb ? ta : tb;
        float hi = ta < tb ? tb : ta;
        /* NaN (0 * inf) from a line lying in a slab plane: the axis keeps the interval */
        if (ta == ta && tb == tb) {
            t0 = lo > t0 ? lo : t0;
            t1 = hi < t1 ? hi : t1;
        }
    }
    return t0 * 0.9999996f <= t1 * 1.0000004f;
}

/* The whole segment, t in [0, 1]. */
MF_INLINE int mf_line_meets_node(const float o[3], const float inv_d[3], const MF_GLOBAL float* bmin,
                                 const MF_GLOBAL float* bmax) {
    return mf_line_part_meets_node(o, inv_d, bmin, bmax, 1.0f);
}

MF_HOT void mf_apply_affine(const MF_GLOBAL MfAffine* a, const float p[3], float w,
                               float out[3]) {
    for (int r = 0; r < 3; ++r)
        out[r] = a->m[4 * r + 0] * p[0] + a->m[4 * r + 1] * p[1] + a->m[4 * r + 2] * p[2] +
                 a->m[4 * r + 3] * w;
}

#ifndef __OPENCL_VERSION__
} /* namespace mflm */
static_assert(sizeof(mflm::MfBvhNode) == 32, "MfBvhNode layout");
static_assert(sizeof(mflm::MfWideNode) == 256, "MfWideNode layout");
static_assert(sizeof(mflm::MfTriangle) == 40, "MfTriangle layout");
static_assert(sizeof(mflm::MfHit) == 8, "MfHit layout");
static_assert(sizeof(mflm::MfLine) == 24, "MfLine layout");
static_assert(sizeof(mflm::MfLineParams) == 64, "MfLineParams layout");
static_assert(sizeof(mflm::MfBundle) == 48, "MfBundle layout");
static_assert(sizeof(mflm::MfFrameHit) == 16, "MfFrameHit layout");
static_assert(sizeof(mflm::MfAffine) == 48, "MfAffine layout");
static_assert(sizeof(mflm::MfMotionGroup) == 48, "MfMotionGroup layout");
static_assert(sizeof(mflm::MfDynamicTask) == 8, "MfDynamicTask layout");
#endif

#endif /* MFLM_SHARED_H */
