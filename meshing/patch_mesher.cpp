// patch_mesher.cpp — OpenMesh welds the triangle soup and finds coplanar triangle pairs that form
// convex quads; each polygon is then cut into a regular grid (paper: "a simple regular mesh
// subdivision"), a sliver triangle into bands across its length (triangle_grid.h).
#include "meshing/patch_mesher.h"

#include "meshing/triangle_grid.h"
#include "util/error.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

namespace mflm {
namespace {

using OMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

struct Polygon {
    std::array<glm::vec3, 4> c;
    int n;
    std::array<glm::vec2, 4> uv{};
};

glm::vec3 to_glm(const OMesh::Point& p) { return glm::vec3(p[0], p[1], p[2]); }

bool convex_planar_quad(const std::array<glm::vec3, 4>& q, glm::vec3 n) {
    for (int k = 0; k < 4; ++k) {
        glm::vec3 a = q[static_cast<std::size_t>(k)], b = q[static_cast<std::size_t>((k + 1) % 4)],
                  c = q[static_cast<std::size_t>((k + 2) % 4)];
        if (glm::dot(glm::cross(b - a, c - b), n) <= 0.0f) return false;
    }
    return true;
}

// Cuts of an edge of length len (checked by planned_patches to fit an int).
int cuts(float len, float patch_size) {
    return std::max(1, static_cast<int>(std::ceil(len / patch_size - 1e-4f)));
}

// The patches gridding polygon q makes, in double: a huge extent overflows any int.
double planned_patches(const Polygon& q, float L) {
    auto n = [&](float len) { return std::max(1.0, std::ceil(double(len) / double(L) - 1e-4)); };
    const auto& c = q.c;
    if (q.n == 4)
        return n(std::max(glm::length(c[1] - c[0]), glm::length(c[2] - c[3]))) *
               n(std::max(glm::length(c[3] - c[0]), glm::length(c[2] - c[1])));
    const float edge[3] = {glm::length(c[1] - c[0]), glm::length(c[2] - c[1]), glm::length(c[0] - c[2])};
    const double k = n(std::max({edge[0], edge[1], edge[2]}));
    const double across = n(edge[(band_apex(edge) + 1) % 3]);
    if (k <= 1e6 && banded_cut(int(k), int(across))) return across * (2.0 * k - 1.0);
    return k * k;
}

// Triangle t cut into bands when it is a sliver (triangle_grid.h: banded_cut), its patches
// appended; returns whether it was.
bool band_triangle(const Polygon& t, float L, std::uint32_t src, std::vector<PatchPolygon>& out) {
    const auto& c = t.c;
    const float edge[3] = {glm::length(c[1] - c[0]), glm::length(c[2] - c[1]), glm::length(c[0] - c[2])};
    const int apex = band_apex(edge);
    const int k = cuts(std::max({edge[0], edge[1], edge[2]}), L), n = cuts(edge[(apex + 1) % 3], L);
    if (!banded_cut(k, n)) return false;
    for (const auto& w : band_corners(apex, k, n)) {
        PatchPolygon pp;
        pp.n_corners = 3;
        pp.source_polygon = src;
        for (std::size_t j = 0; j < 3; ++j) {
            pp.corners[j] = w[j].x * c[0] + w[j].y * c[1] + w[j].z * c[2];
            pp.uv[j] = w[j].x * t.uv[0] + w[j].y * t.uv[1] + w[j].z * t.uv[2];
        }
        out.push_back(pp);
    }
    return true;
}

// Cuts triangle t into n x n patches (row j between v = j/n and (j+1)/n; in a row each cell's
// lower patch, then its upper one); returns n.
int grid_triangle(const Polygon& t, float L, std::uint32_t src, std::vector<PatchPolygon>& out) {
    const glm::vec3 a = t.c[0], b = t.c[1], c = t.c[2];
    int n = cuts(std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)}), L);
    auto P = [&](int i, int j) {
        // barycentric grid point; exact corners at the ends
        if (i == 0 && j == 0) return a;
        if (i == n && j == 0) return b;
        if (i == 0 && j == n) return c;
        float u = float(i) / float(n), v = float(j) / float(n);
        return a * (1.0f - u - v) + b * u + c * v;
    };
    auto T = [&](int i, int j) {
        float u = float(i) / float(n), v = float(j) / float(n);
        return t.uv[0] * (1.0f - u - v) + t.uv[1] * u + t.uv[2] * v;
    };
    auto tri = [&](int i0, int j0, int i1, int j1, int i2, int j2) {
        PatchPolygon pp;
        pp.corners = {P(i0, j0), P(i1, j1), P(i2, j2), glm::vec3(0)};
        pp.uv = {T(i0, j0), T(i1, j1), T(i2, j2), glm::vec2(0)};
        pp.n_corners = 3;
        pp.source_polygon = src;
        out.push_back(pp);
    };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i + j < n; ++i) {
            tri(i, j, i + 1, j, i, j + 1);
            if (i + j + 1 < n) tri(i + 1, j, i + 1, j + 1, i, j + 1);
        }
    return n;
}

// Cuts quad q into nu x nv patches, row by row (v), u within a row; returns {nu, nv}.
std::pair<int, int> grid_quad(const Polygon& q, float L, std::uint32_t src, std::vector<PatchPolygon>& out) {
    const auto& c = q.c;
    int nu = cuts(std::max(glm::length(c[1] - c[0]), glm::length(c[2] - c[3])), L);
    int nv = cuts(std::max(glm::length(c[3] - c[0]), glm::length(c[2] - c[1])), L);
    std::vector<glm::vec3> P(static_cast<std::size_t>((nu + 1) * (nv + 1)));
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i) {
            float u = float(i) / float(nu), v = float(j) / float(nv);
            glm::vec3 p = (c[0] * (1.0f - u) + c[1] * u) * (1.0f - v) +
                          (c[3] * (1.0f - u) + c[2] * u) * v;
            if (i == 0 && j == 0) p = c[0];
            if (i == nu && j == 0) p = c[1];
            if (i == nu && j == nv) p = c[2];
            if (i == 0 && j == nv) p = c[3];
            P[static_cast<std::size_t>(j * (nu + 1) + i)] = p;
        }
    auto at = [&](int i, int j) { return P[static_cast<std::size_t>(j * (nu + 1) + i)]; };
    auto T = [&](int i, int j) {
        float u = float(i) / float(nu), v = float(j) / float(nv);
        return (q.uv[0] * (1.0f - u) + q.uv[1] * u) * (1.0f - v) + (q.uv[3] * (1.0f - u) + q.uv[2] * u) * v;
    };
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            PatchPolygon pp;
            pp.corners = {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
            pp.uv = {T(i, j), T(i + 1, j), T(i + 1, j + 1), T(i, j + 1)};
            pp.n_corners = 4;
            pp.source_polygon = src;
            out.push_back(pp);
        }
    return {nu, nv};
}

// The face that makes a quad with triangle fh (normal n): across its longest shared edge,
// coplanar, convex, and (textured) with texture coordinates affine over the quad; face -1: none.
struct QuadPartner {
    int face = -1;
    std::array<glm::vec3, 4> quad{};
    std::array<glm::vec2, 4> uv{};
};

template <class UvOf>
QuadPartner best_partner(const OMesh& mesh, OMesh::FaceHandle fh, glm::vec3 n,
                         const std::vector<char>& used, bool have_uv, const UvOf& uv_of) {
    QuadPartner best;
    float best_len = -1.0f;
    for (auto heh : mesh.fh_range(fh)) {
        auto opp = mesh.opposite_halfedge_handle(heh);
        if (mesh.is_boundary(opp)) continue;
        auto gh = mesh.face_handle(opp);
        if (used[static_cast<std::size_t>(gh.idx())]) continue;
        const auto hu = mesh.from_vertex_handle(heh), hv = mesh.to_vertex_handle(heh);
        const auto hw = mesh.to_vertex_handle(mesh.next_halfedge_handle(heh));
        const auto hx = mesh.to_vertex_handle(mesh.next_halfedge_handle(opp));
        glm::vec3 u = to_glm(mesh.point(hu)), v = to_glm(mesh.point(hv));
        glm::vec3 w = to_glm(mesh.point(hw)), x = to_glm(mesh.point(hx));
        glm::vec3 m = glm::cross(u - v, x - v);  // normal of the partner (v, u, x)
        float ml = glm::length(m);
        if (!(ml > 0.0f) || glm::dot(m / ml, n) < 0.99999f) continue;
        // the pair's own plane test: x must lie in the plane of (u, v, w)
        float len = glm::length(v - u);
        if (std::fabs(glm::dot(x - u, n)) > 1e-5f * len) continue;
        std::array<glm::vec3, 4> q{u, x, v, w};
        if (!convex_planar_quad(q, n)) continue;
        // textured: the quad's bilinear map must equal the two triangles' maps, i.e. the
        // texture coordinates must be affine over the quad (a parallelogram in uv as in space)
        const glm::vec2 tu = uv_of(hu), tv = uv_of(hv), tw = uv_of(hw), tx = uv_of(hx);
        if (have_uv && glm::length((tu + tv) - (tw + tx)) > 1e-5f * (1.0f + glm::length(tu - tv))) continue;
        if (have_uv && glm::length((u + v) - (w + x)) > 1e-5f * glm::length(u - v)) continue;
        if (len > best_len) {
            best_len = len;
            best.quad = q;
            best.uv = {tu, tx, tv, tw};
            best.face = gh.idx();
        }
    }
    return best;
}

}  // namespace

float patch_area(const PatchPolygon& p) {
    glm::vec3 s = glm::cross(p.corners[1] - p.corners[0], p.corners[2] - p.corners[0]);
    if (p.n_corners == 4) s += glm::cross(p.corners[2] - p.corners[0], p.corners[3] - p.corners[0]);
    return 0.5f * glm::length(s);
}

glm::vec3 patch_normal(const PatchPolygon& p) {
    glm::vec3 s = glm::cross(p.corners[1] - p.corners[0], p.corners[2] - p.corners[0]);
    if (p.n_corners == 4) s += glm::cross(p.corners[2] - p.corners[0], p.corners[3] - p.corners[0]);
    float l = glm::length(s);
    return l > 0.0f ? s / l : glm::vec3(0.0f, 0.0f, 1.0f);
}

std::vector<PatchPolygon> mesh_into_patches(const std::vector<glm::vec3>& positions,
                                            const std::vector<std::uint32_t>& indices,
                                            float patch_size, MeshingStats* stats,
                                            const std::vector<glm::vec2>& uvs,
                                            std::vector<PolygonGrid>* grids) {
    // non-manifold input is expected (touching boxes, exporter seams): such triangles are kept
    // as loose polygons, so OpenMesh's complaints about them are not for the user
    omerr().disable();
    MeshingStats local;
    MeshingStats& st = stats ? *stats : local;
    // OpenMesh vertices are the file's own vertices: exporters share a vertex between the
    // triangles of one surface, so the mesh is manifold where the surface is, whereas welding by
    // position would glue touching objects into non-manifold fans
    OMesh mesh;
    std::vector<OMesh::VertexHandle> handle(positions.size());
    std::vector<std::uint32_t> file_index;  // OpenMesh vertex -> the file's vertex
    auto vertex = [&](std::uint32_t i) -> OMesh::VertexHandle {
        if (!handle[i].is_valid()) {
            const glm::vec3& p = positions[i];
            handle[i] = mesh.add_vertex(OMesh::Point(p.x, p.y, p.z));
            file_index.push_back(i);
        }
        return handle[i];
    };
    const bool have_uv = uvs.size() == positions.size();
    auto uv_of = [&](OMesh::VertexHandle vh) {
        return have_uv ? uvs[file_index[std::size_t(vh.idx())]] : glm::vec2(0.0f);
    };
    std::vector<Polygon> loose;  // triangles OpenMesh could not add (non-manifold)
    st.input_triangles += indices.size() / 3;
    for (std::size_t k = 0; k + 2 < indices.size(); k += 3) {
        glm::vec3 a = positions[indices[k]], b = positions[indices[k + 1]],
                  c = positions[indices[k + 2]];
        glm::vec3 cr = glm::cross(b - a, c - a);
        float scale = std::max({glm::length(b - a), glm::length(c - b), glm::length(a - c)});
        // zero-area and needle triangles (height under 1e-4 of the longest edge) carry no light
        // worth a patch, and their normals are noise
        if (!(glm::length(cr) > 1e-4f * scale * scale)) {
            ++st.dropped_degenerate;
            continue;
        }
        if (indices[k] == indices[k + 1] || indices[k + 1] == indices[k + 2] ||
            indices[k] == indices[k + 2]) {
            ++st.dropped_degenerate;
            continue;
        }
        auto va = vertex(indices[k]), vb = vertex(indices[k + 1]), vc = vertex(indices[k + 2]);
        auto fh = mesh.add_face(va, vb, vc);
        if (!fh.is_valid()) {
            Polygon lp{{a, b, c, glm::vec3(0)}, 3};
            if (have_uv) lp.uv = {uvs[indices[k]], uvs[indices[k + 1]], uvs[indices[k + 2]], glm::vec2(0)};
            loose.push_back(lp);
        }
    }

    std::vector<Polygon> polys;
    std::vector<char> used(mesh.n_faces(), 0);
    for (auto fh : mesh.faces()) {
        if (used[static_cast<std::size_t>(fh.idx())]) continue;
        used[static_cast<std::size_t>(fh.idx())] = 1;
        std::array<glm::vec3, 3> tri;
        std::array<glm::vec2, 3> tri_uv;
        int k = 0;
        for (auto vh : mesh.fv_range(fh)) {
            tri_uv[static_cast<std::size_t>(k)] = uv_of(vh);
            tri[static_cast<std::size_t>(k++)] = to_glm(mesh.point(vh));
        }
        glm::vec3 n = glm::normalize(glm::cross(tri[1] - tri[0], tri[2] - tri[0]));
        const QuadPartner best = best_partner(mesh, fh, n, used, have_uv, uv_of);
        if (best.face >= 0) {
            used[static_cast<std::size_t>(best.face)] = 1;
            polys.push_back({best.quad, 4, best.uv});
            ++st.quads;
        } else {
            polys.push_back({{tri[0], tri[1], tri[2], glm::vec3(0)}, 3,
                             {tri_uv[0], tri_uv[1], tri_uv[2], glm::vec2(0)}});
        }
    }
    polys.insert(polys.end(), loose.begin(), loose.end());
    st.polygons += polys.size();

    double planned = 0.0;
    for (const auto& q : polys) planned += planned_patches(q, patch_size);
    if (!(planned <= kMaxPatches))
        throw InputError("patch size " + std::to_string(patch_size) + " would cut a mesh into " +
                         std::to_string(planned) + " patches (at most " +
                         std::to_string(kMaxPatches) + "); give a larger --patch-size");
    std::vector<PatchPolygon> out;
    out.reserve(static_cast<std::size_t>(planned));
    if (grids) {
        grids->clear();
        grids->reserve(polys.size());
    }
    for (std::size_t p = 0; p < polys.size(); ++p) {
        PolygonGrid g;
        g.corners = polys[p].c;
        g.n_corners = polys[p].n;
        const std::size_t first = out.size();
        if (polys[p].n == 4) {
            std::tie(g.nu, g.nv) = grid_quad(polys[p], patch_size, static_cast<std::uint32_t>(p), out);
        } else if (band_triangle(polys[p], patch_size, static_cast<std::uint32_t>(p), out)) {
            g.banded = true;
        } else {
            g.nu = g.nv = grid_triangle(polys[p], patch_size, static_cast<std::uint32_t>(p), out);
        }
        g.count = static_cast<std::uint32_t>(out.size() - first);
        if (grids) grids->push_back(g);
    }
    return out;
}

}  // namespace mflm
