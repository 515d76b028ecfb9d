// radani_write.cpp — a .radani written: the header and the scene's chunks, then the answers and
// the checksum (RadaniWriter: the two steps apart, so the scene part goes to disk while a solve
// runs).
#include <cstdio>
#include <cstring>

#include "io/binary_file.h"
#include "io/radani.h"
#include "util/error.h"

namespace mflm {
namespace {

// The chunks a reader may skip: orthographic cameras, the contact cover, deforming meshes.
void write_optional_chunks(const RadiosityAnimation& r, ByteWriter& file) {
    // orthographic cameras, in a chunk of their own: a reader that skips it sees perspective ones
    if (std::any_of(r.cameras.begin(), r.cameras.end(),
                    [](const AnimationCamera& c) { return c.orthographic; })) {
        ByteWriter orth;
        orth.put(static_cast<std::uint32_t>(r.cameras.size()));
        for (const auto& c : r.cameras) {
            orth.put(static_cast<std::uint32_t>(c.orthographic));
            orth.put(c.xmag);
            orth.put(c.ymag);
        }
        file.chunk("ORTH", orth);
    }

    if (!r.cover.empty()) {  // which patches a near surface covers: a reader may skip it
        ByteWriter cvrd;
        cvrd.put(static_cast<std::uint32_t>(r.cover.size()));
        cvrd.put_array(r.cover.data(), r.cover.size());
        file.chunk("CVRD", cvrd);
    }

    if (!r.deformed_row.empty()) {  // deforming meshes' corners per frame: a reader may skip it
        ByteWriter dfrm;
        dfrm.put(static_cast<std::uint32_t>(r.deformed_row.size()));
        for (std::int32_t row : r.deformed_row) dfrm.put(row);
        dfrm.put(static_cast<std::uint64_t>(r.deformed_corners.size()));
        for (const auto& c : r.deformed_corners) dfrm.put(c);
        file.chunk("DFRM", dfrm);
    }
}

// Which part of a solve this is (PART): merge reads it.
void write_part(const RadiosityAnimation& r, ByteWriter& file) {
    if (!r.has_part) return;
    ByteWriter part;
    part.put(r.part.options_hash);
    part.put_string(r.part.options);
    part.put(r.part.whole_first);
    part.put(r.part.whole_last);
    part.put(r.part.first_chain);
    part.put(r.part.chains);
    part.put(r.part.chains_total);
    part.put(static_cast<std::uint64_t>(r.part.state_hash.size()));
    part.put_array(r.part.state_hash.data(), r.part.state_hash.size());
    file.chunk("PART", part);
}

}  // namespace

namespace {

// Every byte before the answers: the header and the chunks the solve does not change (r's
// vertices indexed)
ByteWriter scene_bytes(const RadiosityAnimation& r) {
    ByteWriter file;
    file.put_array(kRadaniMagic, 8);
    file.put(kRadaniVersion);
    file.put(static_cast<std::uint32_t>(0));  // flags

    ByteWriter meta;
    meta.put_string(r.scene_name);
    meta.put(r.scene_hash);
    meta.put(r.lines);
    meta.put(r.seed);
    meta.put(r.fps);
    meta.put(r.first_frame);
    meta.put(r.last_frame);
    meta.put(r.patch_size);
    meta.put(static_cast<std::uint32_t>(r.independent ? 1 : 0));
    meta.put_string(r.mflm_version);
    file.chunk("META", meta);

    write_part(r, file);

    ByteWriter meshes;
    meshes.put(static_cast<std::uint32_t>(r.meshes.size()));
    for (const auto& m : r.meshes) {
        meshes.put_string(m.name);
        meshes.put(m.node);
        meshes.put(m.first);
        meshes.put(m.count);
        meshes.put(m.group);
    }
    file.chunk("MESH", meshes);

    ByteWriter patches;
    patches.put(static_cast<std::uint32_t>(r.patches.size()));
    for (const auto& p : r.patches) {
        patches.put(p.area);
        patches.put(p.normal);
        patches.put(p.reflectance);
        patches.put(p.emission);
        patches.put(p.group);
        patches.put(p.n_corners);
        for (const auto& c : p.corners) patches.put(c);
    }
    file.chunk("PTCH", patches);

    ByteWriter groups;
    groups.put(static_cast<std::uint32_t>(r.group_nodes.size()));
    for (std::size_t g = 0; g < r.group_nodes.size(); ++g) {
        groups.put(r.group_nodes[g]);
        groups.put(static_cast<std::uint32_t>(r.group_forward[g].size()));
        groups.put_array(r.group_forward[g].data(), r.group_forward[g].size());
    }
    file.chunk("GRPS", groups);

    ByteWriter cams;
    cams.put(static_cast<std::uint32_t>(r.cameras.size()));
    for (const auto& c : r.cameras) {
        cams.put_string(c.name);
        cams.put_string(c.camera_name);
        cams.put(c.node);
        cams.put(c.yfov);
        cams.put(c.aspect);
        cams.put(c.znear);
        cams.put(c.zfar);
        cams.put(static_cast<std::uint32_t>(c.world.size()));
        cams.put_array(c.world.data(), c.world.size());
    }
    file.chunk("CAMS", cams);
    write_optional_chunks(r, file);

    ByteWriter vidx;
    vidx.put(static_cast<std::uint32_t>(r.vertices.size()));
    for (const auto& v : r.vertices) vidx.put(v);
    vidx.put(static_cast<std::uint64_t>(r.corner_vertex.size()));
    for (auto c : r.corner_vertex) vidx.put(c);
    file.chunk("VIDX", vidx);

    if (!r.frame_solution.empty()) {  // frames sharing a solution: every reader needs it
        ByteWriter fsol;
        fsol.put(r.solutions);
        fsol.put(static_cast<std::uint32_t>(r.frame_solution.size()));
        fsol.put_array(r.frame_solution.data(), r.frame_solution.size());
        file.chunk("FSOL", fsol);
    }

    return file;
}

}  // namespace

RadaniWriter::RadaniWriter(const std::string& path) : file_(path, "the output") {
    if (const std::string why = file_.unwritable(); !why.empty())
        throw EnvironmentError(path + ": cannot write the output (" + why + ")");
}

RadaniWriter::~RadaniWriter() = default;

void RadaniWriter::write_scene(const RadiosityAnimation& r) {
    MFLM_CHECK(!scene_written_, "the scene's chunks written twice");
    MFLM_CHECK(r.corner_vertex.size() == 4 * r.patches.size(), "a .radani's vertices written unindexed");
    ByteWriter bytes = scene_bytes(r);
    if (std::FILE* fp = file_.stream(true)) {
        out_ = std::make_unique<ChunkedFileWriter>(fp);
        out_->bytes(bytes);
        file_.sync_written();  // on disk while the solve runs: the commit's sync is left the answers
    } else {
        scene_ = std::move(bytes);  // (on disk now, a named temporary would outlive a killed process)
    }
    scene_written_ = true;
}

void RadaniWriter::finish(const RadiosityAnimation& r) {
    MFLM_CHECK(scene_written_, "a .radani's answers written before its scene");
    if (!out_) {
        out_ = std::make_unique<ChunkedFileWriter>(file_.stream());
        out_->bytes(scene_);
    }
    // the answers, the file's bulk, go to disk from where they are (memory_plan.h: no copy)
    ChunkedFileWriter& out = *out_;
    out.begin_chunk("RADI", ChunkedFileWriter::vector_bytes(r.radiosity));
    out.put_vector(r.radiosity);
    if (!r.standard_error.empty()) {
        out.begin_chunk("SERR", sizeof(r.error_batches) + ChunkedFileWriter::vector_bytes(r.standard_error));
        out.put(r.error_batches);
        out.put_vector(r.standard_error);
    }
    if (!r.chain_radiosity.empty()) {  // a chain part's chains, for merge
        out.begin_chunk("CHNB", ChunkedFileWriter::vector_bytes(r.chain_radiosity));
        out.put_vector(r.chain_radiosity);
    }
    std::string why;
    const bool ok = out.finish(&why);
    file_.commit(ok, why);
}

void write_radani(const RadiosityAnimation& in, const std::string& path) {
    // a caller that did not index the vertices gets them indexed here
    RadiosityAnimation indexed;
    const bool need_index = in.corner_vertex.size() != 4 * in.patches.size();
    if (need_index) {
        indexed = in;
        index_patch_vertices(indexed);
    }
    const RadiosityAnimation& r = need_index ? indexed : in;
    RadaniWriter w(path);
    w.write_scene(r);
    w.finish(r);
}

}  // namespace mflm
