// radani.cpp — chunked little-endian binary: "MFLMRADA", version, then chunks (tag, length,
// bytes); the last chunk "END!" holds the checksum of every byte before it (WordHash; versions 1
// and 2, byte-wise FNV-1a 64).
#include "io/radani.h"

#include <algorithm>
#include <cmath>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <unordered_map>
#include <unistd.h>

#include "io/binary_file.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace mflm {
namespace {

const char* const kKind = ".radani file";

}  // namespace

RadiosityAnimation read_radani(const std::string& path) {
    return read_radani_from_memory(read_whole_file(path, kKind), path);
}

namespace {

// Every count of one chunk against the others': frames, patches, groups, cameras, cover.
// The deformed rows: one per deforming patch, numbered 0.. in patch order, triangles of a group,
// with their corners at every solution (FSOL; every frame without it).
void check_deformed(const RadiosityAnimation& r, const std::string& path) {
    if (r.deformed_row.empty()) return;
    const auto bad = [&] { throw InputError(path + ": corrupt .radani file (deformed patches)"); };
    if (r.deformed_row.size() != r.patches.size()) bad();
    std::size_t rows = 0;
    for (std::size_t p = 0; p < r.patches.size(); ++p) {
        const std::int32_t row = r.deformed_row[p];
        if (row < 0) continue;
        if (std::size_t(row) != rows++ || r.patches[p].group < 0 || r.patches[p].n_corners != 3) bad();
    }
    if (r.deformed_corners.size() != rows * 3 * std::size_t(std::max(0, r.solution_count()))) bad();
}

// The frame -> solution table: every frame one, every solution below the count (and used).
void check_solutions(const RadiosityAnimation& r, const std::string& path) {
    if (r.frame_solution.empty()) return;
    const auto bad = [&] { throw InputError(path + ": corrupt .radani file (frame solutions)"); };
    if (r.frame_solution.size() != std::size_t(std::max(0, r.frame_count())) || r.solutions == 0 ||
        r.solutions > r.frame_solution.size())
        bad();
    std::vector<char> used(r.solutions, 0);
    for (std::uint32_t s : r.frame_solution) {
        if (s >= r.solutions) bad();
        used[s] = 1;
    }
    if (std::find(used.begin(), used.end(), 0) != used.end()) bad();
}

void check_sizes(const RadiosityAnimation& r, const std::string& path) {
    check_solutions(r, path);
    const std::size_t k = std::size_t(std::max(0, r.frame_count()));
    const std::size_t n = std::size_t(std::max(0, r.solution_count()));
    if (r.radiosity.size() != n * r.patches.size() * 3)
        throw InputError(path + ": corrupt .radani file (radiosity size does not match)");
    if (!r.cover.empty() &&
        (r.cover.size() != r.patches.size() ||
         std::any_of(r.cover.begin(), r.cover.end(), [](std::uint8_t c) { return c > 2; })))
        throw InputError(path + ": corrupt .radani file (cover)");
    for (const auto& m : r.meshes)
        if (std::size_t(m.first) + m.count > r.patches.size())
            throw InputError(path + ": corrupt .radani file (mesh patch range)");
    for (const auto& g : r.group_forward)
        if (g.size() != 12 * k) throw InputError(path + ": corrupt .radani file (group frames)");
    for (const auto& c : r.cameras)
        if (c.world.size() != 12 * k) throw InputError(path + ": corrupt .radani file (camera frames)");
    for (const auto& p : r.patches)
        if (p.group >= std::int32_t(r.group_nodes.size()) || p.n_corners < 3 || p.n_corners > 4)
            throw InputError(path + ": corrupt .radani file (patch record)");
    if (!r.standard_error.empty() && r.standard_error.size() != r.radiosity.size())
        throw InputError(path + ": corrupt .radani file (standard error size)");
    const SolvePart& pt = r.part;
    // (chains at most what --error-batches allows, so no product below can overflow)
    if (r.has_part && (pt.chains == 0 || pt.chains_total > 1024 || pt.chains > pt.chains_total ||
                       pt.first_chain > pt.chains_total - pt.chains || pt.whole_first > r.first_frame ||
                       (!pt.state_hash.empty() && pt.state_hash.size() != std::size_t(std::max(0, r.solution_count()))) ||
                       (!r.chain_radiosity.empty() && r.chain_radiosity.size() != pt.chains * r.radiosity.size())))
        throw InputError(path + ": corrupt .radani file (part)");
    check_deformed(r, path);
}

void check_corner_vertices(const RadiosityAnimation& r, const std::string& path) {
    if (r.corner_vertex.size() != 4 * r.patches.size())
        throw InputError(path + ": corrupt .radani file (corner vertex count)");
    for (std::size_t p = 0; p < r.patches.size(); ++p)
        for (std::uint32_t c = 0; c < r.patches[p].n_corners; ++c)
            if (r.corner_vertex[4 * p + c] >= r.vertices.size())
                throw InputError(path + ": corrupt .radani file (corner vertex index)");
}

void read_meta(ByteReader& rd, RadiosityAnimation& r, const std::string&) {
    r.scene_name = rd.get_string();
    r.scene_hash = rd.get<std::uint64_t>();
    r.lines = rd.get<std::uint64_t>();
    r.seed = rd.get<std::uint64_t>();
    r.fps = rd.get<float>();
    r.first_frame = rd.get<std::int32_t>();
    r.last_frame = rd.get<std::int32_t>();
    r.patch_size = rd.get<float>();
    r.independent = rd.get<std::uint32_t>() != 0;
    r.mflm_version = rd.get_string();
}

void read_part(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    r.has_part = true;
    r.part.options_hash = rd.get<std::uint64_t>();
    r.part.options = rd.get_string();
    r.part.whole_first = rd.get<std::int32_t>();
    r.part.whole_last = rd.get<std::int32_t>();
    r.part.first_chain = rd.get<std::uint64_t>();
    r.part.chains = rd.get<std::uint64_t>();
    r.part.chains_total = rd.get<std::uint64_t>();
    const auto n = rd.get<std::uint64_t>();
    if (n > rd.left() / 8) throw InputError(path + ": corrupt .radani file (part)");
    r.part.state_hash.resize(std::size_t(n));
    rd.get_array(r.part.state_hash.data(), r.part.state_hash.size());
}

void read_chains(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    auto n = rd.get<std::uint64_t>();
    if (n > rd.left() / 4) throw InputError(path + ": corrupt .radani file (chains)");
    r.chain_radiosity.resize(static_cast<std::size_t>(n));
    rd.get_array(r.chain_radiosity.data(), r.chain_radiosity.size());
}

void read_meshes(ByteReader& rd, RadiosityAnimation& r, const std::string&) {
    auto n = rd.get<std::uint32_t>();
    for (std::uint32_t i = 0; i < n; ++i) {
        AnimationMesh m;
        m.name = rd.get_string();
        m.node = rd.get<std::int32_t>();
        m.first = rd.get<std::uint32_t>();
        m.count = rd.get<std::uint32_t>();
        m.group = rd.get<std::int32_t>();
        r.meshes.push_back(m);
    }
}

void read_patches(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    auto n = rd.get<std::uint32_t>();
    if (n > rd.left() / 4) throw InputError(path + ": corrupt .radani file (patch count)");
    r.patches.resize(n);
    for (auto& p : r.patches) {
        p.area = rd.get<float>();
        p.normal = rd.get<glm::vec3>();
        p.reflectance = rd.get<glm::vec3>();
        p.emission = rd.get<glm::vec3>();
        p.group = rd.get<std::int32_t>();
        p.n_corners = rd.get<std::uint32_t>();
        for (auto& c : p.corners) c = rd.get<glm::vec3>();
    }
}

void read_groups(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    auto n = rd.get<std::uint32_t>();
    for (std::uint32_t g = 0; g < n; ++g) {
        r.group_nodes.push_back(rd.get<std::int32_t>());
        auto m = rd.get<std::uint32_t>();
        if (m > rd.left() / 4) throw InputError(path + ": corrupt .radani file (groups)");
        r.group_forward.emplace_back(m);
        rd.get_array(r.group_forward.back().data(), m);
    }
}

void read_cameras(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    auto n = rd.get<std::uint32_t>();
    for (std::uint32_t i = 0; i < n; ++i) {
        AnimationCamera c;
        c.name = rd.get_string();
        c.camera_name = rd.get_string();
        c.node = rd.get<std::int32_t>();
        c.yfov = rd.get<float>();
        c.aspect = rd.get<float>();
        c.znear = rd.get<float>();
        c.zfar = rd.get<float>();
        auto m = rd.get<std::uint32_t>();
        if (m > rd.left() / 4) throw InputError(path + ": corrupt .radani file (cameras)");
        c.world.resize(m);
        rd.get_array(c.world.data(), m);
        r.cameras.push_back(std::move(c));
    }
}

void read_orthographic(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    auto n = rd.get<std::uint32_t>();
    if (n != r.cameras.size())
        throw InputError(path + ": corrupt .radani file (orthographic cameras)");
    for (auto& c : r.cameras) {
        c.orthographic = rd.get<std::uint32_t>() != 0;
        c.xmag = rd.get<float>();
        c.ymag = rd.get<float>();
        if (c.orthographic && !(c.xmag > 0.0f && c.ymag > 0.0f && std::isfinite(c.xmag) &&
                                std::isfinite(c.ymag)))
            throw InputError(path + ": corrupt .radani file (orthographic cameras)");
    }
}

void read_vertices(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    auto nv = rd.get<std::uint32_t>();
    if (nv > rd.left() / 12) throw InputError(path + ": corrupt .radani file (vertices)");
    r.vertices.resize(nv);
    for (auto& v : r.vertices) v = rd.get<glm::vec3>();
    auto nc = rd.get<std::uint64_t>();
    if (nc > rd.left() / 4) throw InputError(path + ": corrupt .radani file (corner vertices)");
    r.corner_vertex.resize(static_cast<std::size_t>(nc));
    for (auto& c : r.corner_vertex) c = rd.get<std::uint32_t>();
}

void read_deformed(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    auto n = rd.get<std::uint32_t>();
    if (n > rd.left() / 4) throw InputError(path + ": corrupt .radani file (deformed patches)");
    r.deformed_row.resize(n);
    for (auto& row : r.deformed_row) row = rd.get<std::int32_t>();
    auto nc = rd.get<std::uint64_t>();
    if (nc > rd.left() / 12) throw InputError(path + ": corrupt .radani file (deformed corners)");
    r.deformed_corners.resize(static_cast<std::size_t>(nc));
    for (auto& c : r.deformed_corners) c = rd.get<glm::vec3>();
}

void read_cover(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    auto n = rd.get<std::uint32_t>();
    if (n > rd.left()) throw InputError(path + ": corrupt .radani file (cover)");
    r.cover.resize(n);
    rd.get_array(r.cover.data(), r.cover.size());
}

void read_standard_error(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    r.error_batches = rd.get<std::uint32_t>();
    auto n = rd.get<std::uint64_t>();
    if (n > rd.left() / 4) throw InputError(path + ": corrupt .radani file (standard error)");
    r.standard_error.resize(static_cast<std::size_t>(n));
    rd.get_array(r.standard_error.data(), r.standard_error.size());
}

void read_frame_solutions(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    r.solutions = rd.get<std::uint32_t>();
    auto n = rd.get<std::uint32_t>();
    if (n == 0 || n > rd.left() / 4) throw InputError(path + ": corrupt .radani file (frame solutions)");
    r.frame_solution.resize(n);
    rd.get_array(r.frame_solution.data(), r.frame_solution.size());
}

void read_radiosity(ByteReader& rd, RadiosityAnimation& r, const std::string& path) {
    auto n = rd.get<std::uint64_t>();
    if (n > rd.left() / 4) throw InputError(path + ": corrupt .radani file (radiosity)");
    r.radiosity.resize(static_cast<std::size_t>(n));
    rd.get_array(r.radiosity.data(), r.radiosity.size());
}

// The chunks this version reads, each by its reader (docs/radani.md); others are skipped.
using ChunkReader = void (*)(ByteReader&, RadiosityAnimation&, const std::string& path);
const std::pair<const char*, ChunkReader> kChunkReaders[] = {
    {"META", read_meta},
    {"PART", read_part},
    {"CHNB", read_chains},
    {"MESH", read_meshes},
    {"PTCH", read_patches},
    {"GRPS", read_groups},
    {"CAMS", read_cameras},
    {"ORTH", read_orthographic},
    {"VIDX", read_vertices},
    {"CVRD", read_cover},
    {"DFRM", read_deformed},
    {"SERR", read_standard_error},
    {"FSOL", read_frame_solutions},
    {"RADI", read_radiosity}};

}  // namespace

RadiosityAnimation read_radani_from_memory(const std::vector<unsigned char>& bytes, const std::string& path) {
    if (bytes.size() < 16 || std::memcmp(bytes.data(), kRadaniMagic, 8) != 0)
        throw InputError(path + ": not a .radani file");
    std::uint32_t version;
    std::memcpy(&version, bytes.data() + 8, 4);
    if (version > kRadaniVersion)
        throw InputError(path + ": .radani version " + std::to_string(version) +
                         " is newer than this mflm reads (" + std::to_string(kRadaniVersion) +
                         "); update mflm");
    RadiosityAnimation r;
    bool have_meta = false, have_rad = false, have_vidx = false;
    for (const Chunk& ch : split_chunks(bytes, path, kKind, version <= 2)) {
        ByteReader rd(ch.body, ch.size, path, std::string(kKind) + ", chunk " + ch.tag);
        for (const auto& [tag, read] : kChunkReaders)
            if (ch.tag == tag) read(rd, r, path);
        have_meta = have_meta || ch.tag == "META";
        have_rad = have_rad || ch.tag == "RADI";
        have_vidx = have_vidx || ch.tag == "VIDX";
    }
    if (!have_meta || !have_rad) throw InputError(path + ": corrupt .radani file (chunks missing)");
    check_sizes(r, path);
    if (!have_vidx) index_patch_vertices(r);
    check_corner_vertices(r, path);
    return r;
}

}  // namespace mflm
