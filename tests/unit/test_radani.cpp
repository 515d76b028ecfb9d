// test_radani.cpp — the .radani file: round trip, truncation, corruption, newer versions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/binary_file.h"
#include "io/radani.h"
#include "support/test_util.h"
#include "util/error.h"

using namespace mflm;

namespace {
RadiosityAnimation sample() {
    RadiosityAnimation r;
    r.scene_name = "room";
    r.scene_hash = 0x1234567890abcdefull;
    r.lines = 1000;
    r.seed = 7;
    r.first_frame = 2;
    r.last_frame = 4;
    r.patch_size = 0.5f;
    r.mflm_version = "test";
    r.meshes.push_back({"wall", 0, 0, 2, -1});
    AnimationPatch p;
    p.area = 1.5f;
    p.corners[1] = glm::vec3(1, 0, 0);
    r.patches = {p, p};
    r.group_nodes = {3};
    r.group_forward = {std::vector<float>(36, 0.5f)};
    for (int i = 0; i < 3 * 2 * 3; ++i) r.radiosity.push_back(float(i));
    AnimationCamera cam;
    cam.name = "cam";
    cam.camera_name = "Camera";
    cam.node = 5;
    cam.yfov = 0.7f;
    for (int i = 0; i < 36; ++i) cam.world.push_back(float(i) * 0.25f);
    r.cameras = {cam};
    return r;
}
std::vector<char> bytes_of(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void write_bytes(const std::string& p, const std::vector<char>& b) {
    std::ofstream out(p, std::ios::binary);
    out.write(b.data(), std::streamsize(b.size()));
}
}  // namespace

TEST(RadiosityAnimation, RoundTrip) {
    std::string path = mflm::testing::temp_path("rt.radani");
    write_radani(sample(), path);
    RadiosityAnimation r = read_radani(path);
    EXPECT_EQ(r.scene_name, "room");
    EXPECT_EQ(r.scene_hash, 0x1234567890abcdefull);
    EXPECT_EQ(r.frame_count(), 3);
    EXPECT_EQ(r.radiosity, sample().radiosity);
    EXPECT_EQ(r.patches[1].corners[1], glm::vec3(1, 0, 0));
    EXPECT_EQ(r.group_forward[0], std::vector<float>(36, 0.5f));
    ASSERT_EQ(r.cameras.size(), 1u);
    EXPECT_EQ(r.cameras[0].name, "cam");
    EXPECT_EQ(r.cameras[0].camera_name, "Camera");
    EXPECT_EQ(r.cameras[0].node, 5);
    EXPECT_FLOAT_EQ(r.cameras[0].yfov, 0.7f);
    EXPECT_EQ(r.cameras[0].world, sample().cameras[0].world);
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
        EXPECT_EQ(e.path().filename().string().find("rt.tmp."), std::string::npos) << e.path();
}

TEST(RadiosityAnimation, OrthographicCamerasRoundTrip) {
    std::string path = mflm::testing::temp_path("rt_orth.radani");
    RadiosityAnimation in = sample();
    in.cameras.push_back(in.cameras[0]);
    in.cameras[1].orthographic = true;
    in.cameras[1].xmag = 3.0f;
    in.cameras[1].ymag = 2.0f;
    write_radani(in, path);
    RadiosityAnimation r = read_radani(path);
    ASSERT_EQ(r.cameras.size(), 2u);
    EXPECT_FALSE(r.cameras[0].orthographic);
    EXPECT_TRUE(r.cameras[1].orthographic);
    EXPECT_EQ(r.cameras[1].xmag, 3.0f);
    EXPECT_EQ(r.cameras[1].ymag, 2.0f);
}

TEST(RadiosityAnimation, CoverRoundTripsAndIsChecked) {
    std::string path = mflm::testing::temp_path("rt_cover.radani");
    RadiosityAnimation in = sample();
    write_radani(in, path);
    EXPECT_TRUE(read_radani(path).cover.empty());  // nothing covered: no CVRD chunk
    in.cover = {1, 2};
    write_radani(in, path);
    EXPECT_EQ(read_radani(path).cover, in.cover);
    in.cover = {1, 3};  // no such class
    write_radani(in, path);
    EXPECT_THROW(read_radani(path), InputError);
    in.cover = {1};  // not one per patch
    write_radani(in, path);
    EXPECT_THROW(read_radani(path), InputError);
}

TEST(RadiosityAnimation, TruncatedCorruptAndNewerFilesAreRejected) {
    std::string path = mflm::testing::temp_path("bad.radani");
    write_radani(sample(), path);
    auto good = bytes_of(path);
    for (std::size_t cut : {std::size_t(0), std::size_t(10), good.size() / 2, good.size() - 1}) {
        write_bytes(path, std::vector<char>(good.begin(), good.begin() + std::ptrdiff_t(cut)));
        EXPECT_THROW(read_radani(path), InputError) << "cut at " << cut;
    }
    auto flipped = good;
    flipped[good.size() / 2] ^= 0x40;
    write_bytes(path, flipped);
    try {
        read_radani(path);
        FAIL() << "a flipped byte was not detected";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
    }
    auto newer = good;
    newer[8] = 99;
    write_bytes(path, newer);
    try {
        read_radani(path);
        FAIL() << "a newer version was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("newer"), std::string::npos) << e.what();
    }
    EXPECT_THROW(read_radani(mflm::testing::temp_path("missing.radani")), InputError);
}

TEST(RadiosityAnimation, WrittenInTwoStepsTheFileIsTheSameAndAppearsOnlyAtTheEnd) {
    RadiosityAnimation r = sample();
    r.standard_error.assign(r.radiosity.size(), 0.25f);
    r.error_batches = 4;
    r.chain_radiosity.assign(2 * r.radiosity.size(), 0.5f);
    index_patch_vertices(r);
    const std::string whole = mflm::testing::temp_path("whole.radani"), steps = mflm::testing::temp_path("steps.radani");
    write_radani(r, whole);
    std::filesystem::remove(steps);
    {
        RadaniWriter w(steps);
        RadiosityAnimation scene_only = r;  // the answers are not there yet when the scene is written
        scene_only.radiosity.clear();
        scene_only.standard_error.clear();
        scene_only.chain_radiosity.clear();
        w.write_scene(scene_only);
        EXPECT_FALSE(std::filesystem::exists(steps));
        w.finish(r);
    }
    EXPECT_EQ(bytes_of(steps), bytes_of(whole));
    // begun and dropped (the solve failed): nothing in place, no temporary beside it
    const std::string dropped = mflm::testing::temp_path("dropped_dir");
    std::filesystem::remove_all(dropped);
    std::filesystem::create_directories(dropped);
    {
        RadaniWriter w(dropped + "/x.radani");
        w.write_scene(r);
    }
    EXPECT_TRUE(std::filesystem::is_empty(dropped));
    // the answers before the scene, or unindexed vertices: a bug, said so
    RadaniWriter early(dropped + "/y.radani");
    EXPECT_THROW(early.finish(r), InternalError);
    RadiosityAnimation unindexed = sample();
    EXPECT_THROW(early.write_scene(unindexed), InternalError);
}

TEST(RadiosityAnimation, UnwritableDirectoryIsAnEnvironmentError) {
    EXPECT_THROW(write_radani(sample(), "/nonexistent-dir/x.radani"), EnvironmentError);
}

// Frames 2 and 4 share a solution, frame 3 has its own: two solutions for three frames.
TEST(RadiosityAnimation, FramesSharingASolutionRoundTripAndAreChecked) {
    RadiosityAnimation s = sample();
    s.frame_solution = {0, 1, 0};
    s.solutions = 2;
    s.radiosity.resize(2 * 2 * 3);
    s.standard_error.assign(s.radiosity.size(), 0.25f);
    const std::string path = mflm::testing::temp_path("fsol.radani");
    write_radani(s, path);
    const auto bytes = bytes_of(path);
    std::uint32_t version = 0;
    std::memcpy(&version, bytes.data() + 8, 4);
    EXPECT_EQ(version, kRadaniVersion);
    RadiosityAnimation r = read_radani(path);
    EXPECT_EQ(r.frame_count(), 3);
    EXPECT_EQ(r.solution_count(), 2);
    EXPECT_EQ(r.frame_solution, s.frame_solution);
    EXPECT_EQ(r.frame_radiosity(2)[5], s.radiosity[5]);
    EXPECT_EQ(r.frame_radiosity(1)[0], s.radiosity[6]);
    EXPECT_EQ(r.radiosity_of_frames(0, 3).size(), 3u * 2 * 3);
    // a table naming a solution that is not there, or leaving one unused, is refused
    for (const std::vector<std::uint32_t>& table : {std::vector<std::uint32_t>{0, 2, 0}, {0, 0, 0}}) {
        RadiosityAnimation bad = s;
        bad.frame_solution = table;
        write_radani(bad, path);
        EXPECT_THROW(read_radani(path), InputError);
    }
}

// Versions 1 and 2 (their END! the FNV-1a of every byte before it) are still read; a version 3
// file checked byte by byte is corrupt.
TEST(RadiosityAnimation, OlderVersionsWithTheByteChecksumAreRead) {
    const std::string path = mflm::testing::temp_path("older.radani");
    write_radani(sample(), path);
    auto bytes = bytes_of(path);
    const std::size_t end = bytes.size() - 20;  // END!: tag, length, the u64 checksum
    ASSERT_EQ(std::string(bytes.data() + end, 4), "END!");
    auto with_byte_sum = [&](std::uint32_t version) {
        auto b = bytes;
        std::memcpy(b.data() + 8, &version, 4);
        const std::uint64_t sum = fnv1a(reinterpret_cast<const unsigned char*>(b.data()), end);
        std::memcpy(b.data() + end + 12, &sum, 8);
        return b;
    };
    for (std::uint32_t version : {1u, 2u}) {
        write_bytes(path, with_byte_sum(version));
        EXPECT_EQ(read_radani(path).radiosity, sample().radiosity) << "version " << version;
    }
    write_bytes(path, with_byte_sum(3));
    EXPECT_THROW(read_radani(path), InputError);
}

// Fed piece by piece, in any cut, the word hash is the one of the whole; it tells apart bytes
// the same words would hide (a tail) and is not the byte-wise FNV-1a.
TEST(WordHash, PiecesGiveTheWholesHash) {
    std::vector<unsigned char> bytes(1000);
    for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<unsigned char>(i * 7 + 3);
    WordHash whole;
    whole.add(bytes.data(), bytes.size());
    for (std::size_t piece : {1, 3, 7, 8, 9, 64, 333}) {
        WordHash h;
        for (std::size_t at = 0; at < bytes.size(); at += piece)
            h.add(bytes.data() + at, std::min(piece, bytes.size() - at));
        EXPECT_EQ(h.value(), whole.value()) << "pieces of " << piece;
    }
    WordHash shorter;
    shorter.add(bytes.data(), bytes.size() - 1);
    EXPECT_NE(shorter.value(), whole.value());
    EXPECT_NE(whole.value(), fnv1a(bytes.data(), bytes.size()));
}

// The streamed writer makes the very bytes of the framing (chunks, END! with the word hash of
// every byte before it), and says when the disk is full.
TEST(ChunkedFileWriter, WritesWhatByteWriterWritesAndReportsAFullDisk) {
    ByteWriter whole, body;
    whole.put_array("MFLMTEST", 8);
    body.put(std::uint32_t(7));
    whole.chunk("SMAL", body);
    const std::vector<float> big(1000, 0.5f);
    ByteWriter big_body;
    big_body.put_vector(big);
    whole.chunk("BIGG", big_body);
    ByteWriter sum;
    WordHash hash;
    hash.add(whole.bytes.data(), whole.bytes.size());
    sum.put(hash.value());
    whole.chunk("END!", sum);
    const std::string path = mflm::testing::temp_path("stream.bin");
    {
        ByteWriter head;
        head.put_array("MFLMTEST", 8);
        head.chunk("SMAL", body);
        ChunkedFileWriter out(path);
        out.bytes(head);
        out.begin_chunk("BIGG", ChunkedFileWriter::vector_bytes(big));
        out.put_vector(big);
        std::string why;
        ASSERT_TRUE(out.finish(&why)) << why;
    }
    const auto streamed = bytes_of(path);
    ASSERT_EQ(streamed.size(), whole.bytes.size());
    EXPECT_EQ(std::memcmp(streamed.data(), whole.bytes.data(), streamed.size()), 0);
    // a chunk given the wrong length is refused
    {
        ChunkedFileWriter out(path);
        out.begin_chunk("BIGG", 5);
        out.put_vector(big);
        std::string why;
        EXPECT_FALSE(out.finish(&why));
        EXPECT_NE(why.find("longer"), std::string::npos) << why;
    }
    if (std::filesystem::exists("/dev/full")) {
        ChunkedFileWriter out("/dev/full");
        out.begin_chunk("BIGG", ChunkedFileWriter::vector_bytes(big));
        out.put_vector(big);
        std::string why;
        EXPECT_FALSE(out.finish(&why));
        EXPECT_FALSE(why.empty());
    }
}
