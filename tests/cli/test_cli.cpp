// test_cli.cpp — the mflm program as a user meets it: bad input of every kind ends with one line
// naming the file or option, exit code 2 and no output; interrupted solves resume exactly.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <spawn.h>
#include <sys/wait.h>
#include <thread>

#include "cli/cli_support.h"
#include "support/test_scenes.h"
#include "support/test_util.h"
#include "util/error.h"

extern char** environ;

namespace mflm::testing {
namespace {

GScene small_scene() { return parallel_squares(1.0f, 0.5f, 1.0f); }

nlohmann::json scene_json(const GScene& s, const std::string& dir) {
    write_gltf(s, dir + "/scene_base.gltf");
    return nlohmann::json::parse(slurp(dir + "/scene_base.gltf"));
}

// Solves `scene` (a file in dir) to out.radani, expecting a bad-input failure.
void expect_scene_rejected(const std::string& dir, const std::string& scene,
                           const std::string& says) {
    const CliRun r = mflm({"solve", scene, "-o", "out.radani", "--lines", "2000"}, dir);
    expect_bad_input(r, dir, scene, says);
    // mflm run must not leave its output directory either
    const CliRun rr = mflm({"run", scene, "-o", "frames", "--lines", "2000"}, dir);
    expect_bad_input(rr, dir, scene, says);
}

TEST(BadScene, MissingFile) {
    const std::string d = work_dir("missing");
    expect_scene_rejected(d, "scene_none.gltf", "no such scene file");
}

TEST(BadScene, NotGltfExtension) {
    const std::string d = work_dir("ext");
    write_text(d + "/scene.obj", "v 0 0 0\n");
    expect_scene_rejected(d, "scene.obj", "not a glTF file");
}

TEST(BadScene, TruncatedGltf) {
    const std::string d = work_dir("truncated");
    const std::string text = scene_json(small_scene(), d).dump();
    write_text(d + "/scene.gltf", text.substr(0, text.size() / 2));
    expect_scene_rejected(d, "scene.gltf", "invalid glTF");
}

TEST(BadScene, EmptyAndGarbageFiles) {
    const std::string d = work_dir("garbage");
    write_text(d + "/scene_empty.gltf", "");
    expect_scene_rejected(d, "scene_empty.gltf", "invalid glTF");
    write_text(d + "/scene_bin.glb", std::string("glTF\x02\0\0\0\xff\xff\xff\x7f", 12) + "junk");
    expect_scene_rejected(d, "scene_bin.glb", "invalid glTF");
}

TEST(BadScene, TruncatedGlb) {
    const std::string d = work_dir("glb");
    const std::string glb = slurp(std::string(MFLM_DATA_DIR) + "/blender_room.glb");
    ASSERT_GT(glb.size(), 1000u);
    for (double cut : {0.02, 0.5, 0.99}) {
        write_text(d + "/scene.glb", glb.substr(0, std::size_t(double(glb.size()) * cut)));
        expect_scene_rejected(d, "scene.glb", "glTF");
    }
}

TEST(BadScene, AccessorPastItsBuffer) {
    const std::string d = work_dir("accessor");
    auto j = scene_json(small_scene(), d);
    j["accessors"][0]["count"] = 1000000;
    write_text(d + "/scene.gltf", j.dump());
    expect_scene_rejected(d, "scene.gltf", "accessor");
    j = scene_json(small_scene(), d);
    j["accessors"][0]["count"] = std::uint64_t(1) << 62;  // sums overflow
    write_text(d + "/scene.gltf", j.dump());
    expect_scene_rejected(d, "scene.gltf", "");
    j = scene_json(small_scene(), d);
    j["accessors"][0]["byteOffset"] = (std::uint64_t(1) << 63) + 8;
    write_text(d + "/scene.gltf", j.dump());
    expect_scene_rejected(d, "scene.gltf", "");
    j = scene_json(small_scene(), d);
    j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99;
    write_text(d + "/scene.gltf", j.dump());
    expect_scene_rejected(d, "scene.gltf", "accessor");
}

TEST(BadScene, IndexPastVertexCount) {
    const std::string d = work_dir("index");
    GScene s = small_scene();
    s.meshes[1].indices[2] = 7;
    write_gltf(s, d + "/scene.gltf");
    expect_scene_rejected(d, "scene.gltf", "past the vertex count");
}

TEST(BadScene, NanAndInfinitePositions) {
    const std::string d = work_dir("nan");
    for (float bad : {std::nanf(""), INFINITY, -INFINITY}) {
        GScene s = small_scene();
        s.meshes[0].positions[1].y = bad;
        write_gltf(s, d + "/scene.gltf");
        expect_scene_rejected(d, "scene.gltf", "NaN or infinite");
    }
}

TEST(BadScene, ReflectanceOutsideUnitRange) {
    const std::string d = work_dir("rho");
    for (float rho : {1.5f, -0.1f}) {
        GScene s = small_scene();
        s.materials[1].rho = glm::vec3(0.5f, rho, 0.5f);
        write_gltf(s, d + "/scene.gltf");
        expect_scene_rejected(d, "scene.gltf", "baseColorFactor");
    }
}

TEST(BadScene, NegativeEmission) {
    const std::string d = work_dir("emission");
    GScene s = small_scene();
    s.materials[0].emissive = glm::vec3(-1.0f);
    write_gltf(s, d + "/scene.gltf");
    expect_scene_rejected(d, "scene.gltf", "emissiveFactor");
    auto j = scene_json(small_scene(), d);
    j["materials"][0]["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"] = -3.0;
    write_text(d + "/scene.gltf", j.dump());
    expect_scene_rejected(d, "scene.gltf", "emissiveStrength");
}

TEST(BadScene, MissingBufferAndImage) {
    const std::string d = work_dir("buffer");
    auto j = scene_json(small_scene(), d);
    j["buffers"][0]["uri"] = "scene_gone.bin";
    write_text(d + "/scene.gltf", j.dump());
    expect_scene_rejected(d, "scene.gltf", "scene_gone.bin");
    GScene s = small_scene();
    s.materials[1].texture_uri = "scene_gone.png";
    s.meshes[1].texcoords.assign(s.meshes[1].positions.size(), glm::vec2(0.5f));
    write_gltf(s, d + "/scene.gltf");
    expect_scene_rejected(d, "scene.gltf", "scene_gone.png");
}

TEST(BadScene, RequiredExtensionNotImplemented) {
    const std::string d = work_dir("required");
    auto j = scene_json(small_scene(), d);
    j["extensionsUsed"] = {"KHR_texture_basisu"};
    j["extensionsRequired"] = {"KHR_texture_basisu"};
    write_text(d + "/scene.gltf", j.dump());
    expect_scene_rejected(d, "scene.gltf", "KHR_texture_basisu");
}

TEST(BadScene, NoSurfaces) {
    const std::string d = work_dir("empty");
    GScene s;
    s.materials.push_back({"m"});
    write_gltf(s, d + "/scene.gltf");
    expect_scene_rejected(d, "scene.gltf", "");
}

TEST(BadOptions, UnknownOptionAndBadValues) {
    const std::string d = work_dir("options");
    write_gltf(small_scene(), d + "/scene.gltf");
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "out.radani", "--bogus"}, d), d, "--bogus",
                     "");
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "out.radani", "--lines", "lots"}, d), d,
                     "--lines", "");
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "out.radani", "--lines", "0"}, d), d,
                     "--lines", "");
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "out.radani", "--fps", "-24"}, d), d,
                     "--fps", "");
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "out.radani", "--transfer", "magic"}, d),
                     d, "--transfer", "");
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "out.radani", "--checkpoint-every", "-1"}, d),
                     d, "--checkpoint-every", "");
    expect_bad_input(mflm({"frobnicate"}, d), d, "frobnicate", "");
}

TEST(BadOptions, EmptyOrReversedFrames) {
    const std::string d = work_dir("frames");
    write_gltf(sliding_plate(10), d + "/scene.gltf");
    for (const char* fr : {"5-2", "-3", "a-b", "", "2-"}) {
        SCOPED_TRACE(fr);
        expect_bad_input(mflm({"solve", "scene.gltf", "-o", "out.radani", "--frames", fr}, d), d,
                         "--frames", "");
    }
}

TEST(BadOptions, UnwritableOutput) {
    const std::string d = work_dir("unwritable");
    write_gltf(small_scene(), d + "/scene.gltf");
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "nodir/out.radani", "--lines", "2000"}, d),
                     d, "nodir/out.radani", "does not exist");
    write_text(d + "/scene_file", "x");
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "scene_file/out.radani", "--lines", "2000"}, d),
                     d, "scene_file/out.radani", "");
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", "/proc/out.radani", "--lines", "2000"}, d),
                     d, "/proc/out.radani", "cannot write");
    // a directory whose permissions refuse the file (even root's): said before the solve, not
    // after it (the writer asks the directory first)
    const CliRun self = mflm({"solve", "scene.gltf", "-o", "/proc/self/out.radani", "--lines", "2000"}, d);
    expect_bad_input(self, d, "/proc/self/out.radani", "cannot write");
    EXPECT_EQ(self.err.find("solve:"), std::string::npos) << self.err;
    expect_bad_input(mflm({"solve", "scene.gltf", "-o", d, "--lines", "2000"}, d), d, d,
                     "is a directory");
    expect_bad_input(mflm({"run", "scene.gltf", "-o", "/proc/frames", "--lines", "2000"}, d), d,
                     "/proc/frames", "");
}

TEST(BadRadani, RenderAndStatsRejectBrokenFiles) {
    const std::string d = work_dir("radani");
    write_text(d + "/scene_bad.radani", "MFLMRADA\x01\0\0\0\0\0\0\0garbage");
    expect_bad_input(mflm({"stats", "scene_bad.radani", "--json"}, d), d, "scene_bad.radani", "");
    expect_bad_input(mflm({"render", "scene_bad.radani", "-o", "frames"}, d), d,
                     "scene_bad.radani", "");
    expect_bad_input(mflm({"stats", "scene_missing.radani", "--json"}, d), d,
                     "scene_missing.radani", "");
}

TEST(Environment, NoOpenClPlatformNamesThePackage) {
    const std::string d = work_dir("noplatform");
    write_gltf(small_scene(), d + "/scene.gltf");
    const CliRun r = mflm({"solve", "scene.gltf", "-o", "out.radani", "--lines", "2000"}, d,
                       "OCL_ICD_VENDORS=" + d + "/no_vendors OCL_ICD_FILENAMES= ");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.last_line().find("pocl-opencl-icd"), std::string::npos) << r.err;
    EXPECT_TRUE(outputs_in(d).empty());
}

TEST(Environment, NoMatchingDeviceListsTheDevices) {
    const std::string d = work_dir("nodevice");
    write_gltf(small_scene(), d + "/scene.gltf");
    const CliRun r = mflm({"solve", "scene.gltf", "-o", "out.radani", "--device", "quantum"}, d);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("no OpenCL device matches 'quantum'"), std::string::npos) << r.err;
    EXPECT_TRUE(outputs_in(d).empty());
}

TEST(Environment, KernelBuildFailureShowsTheLog) {
    try {
        test_cl().build_program("broken.cl", "kernel void k(global float* x) { x[0] = y; }");
        FAIL() << "a broken program built";
    } catch (const InternalError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("broken.cl failed to build"), std::string::npos) << m;
        EXPECT_NE(m.find("y"), std::string::npos) << m;
        EXPECT_NE(m.find("error"), std::string::npos) << "the build log: " << m;
    }
}

// --- nothing lost ---------------------------------------------------------------------------

// Solves with checkpoints, stops the solve with `sig` once a checkpoint exists, resumes, and
// compares with an uninterrupted solve.
void interrupt_and_resume(int sig, const std::vector<std::string>& extra, const std::string& name) {
    const std::string d = work_dir(name);
    write_gltf(sliding_plate(24), d + "/scene.gltf");
    std::vector<std::string> args = {"solve", "scene.gltf", "--lines", "250k", "--threads", "2"};
    args.insert(args.end(), extra.begin(), extra.end());
    auto with = [&](const std::vector<std::string>& more) { return with_args(args, more); };
    const CliRun full = mflm(with({"-o", "full.radani"}), d);
    ASSERT_EQ(full.code, 0) << full.err;

    const pid_t pid = spawn_mflm(with({"-o", "cut.radani", "--checkpoint-every", "0.05"}), d);
    ASSERT_TRUE(wait_for_file(d + "/cut.radani.partial", 60.0)) << slurp(d + "/stderr_bg.txt");
    kill(pid, sig);
    const int code = wait_exit(pid);
    const std::string err = slurp(d + "/stderr_bg.txt");
    if (fs::exists(d + "/cut.radani")) {
        GTEST_SKIP() << "the solve finished before the signal came";
    }
    if (sig == SIGKILL) EXPECT_EQ(code, 128 + SIGKILL);
    else {
        EXPECT_EQ(code, 128 + sig) << err;  // (130 for SIGINT, 143 for SIGTERM)
        EXPECT_NE(err.find("--resume"), std::string::npos) << err;
    }
    ASSERT_TRUE(fs::exists(d + "/cut.radani.partial"));
    for (const auto& e : fs::directory_iterator(d))  // no half-written files
        EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();

    const CliRun resumed = mflm(with({"-o", "cut.radani", "--resume"}), d);
    ASSERT_EQ(resumed.code, 0) << resumed.err;
    EXPECT_NE(resumed.err.find("going on from"), std::string::npos) << resumed.err;
    EXPECT_FALSE(fs::exists(d + "/cut.radani.partial")) << "the checkpoint outlived the output";
    EXPECT_EQ(patch_answer(d, "cut.radani"), patch_answer(d, "full.radani"));
}

TEST(Checkpoint, SigintThenResumeGivesTheUninterruptedResult) {
    interrupt_and_resume(SIGINT, {}, "sigint");
}

TEST(Checkpoint, SigkillThenResumeGivesTheUninterruptedResult) {
    interrupt_and_resume(SIGKILL, {}, "sigkill");
}

TEST(Checkpoint, SigtermInGroupsThenResume) {
    interrupt_and_resume(SIGTERM, {"--group", "6"}, "sigterm_groups");
}

TEST(Checkpoint, ResumeWithOtherOptionsIsRefused) {
    const std::string d = work_dir("mismatch");
    write_gltf(sliding_plate(24), d + "/scene.gltf");
    const pid_t pid = spawn_mflm({"solve", "scene.gltf", "-o", "cut.radani", "--lines", "400k",
                                  "--checkpoint-every", "0.05"},
                                 d);
    ASSERT_TRUE(wait_for_file(d + "/cut.radani.partial", 60.0));
    kill(pid, SIGKILL);
    wait_exit(pid);
    const CliRun r = mflm({"solve", "scene.gltf", "-o", "cut.radani", "--lines", "400k", "--seed",
                        "7", "--resume"},
                       d);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.last_line().find("cut.radani.partial"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d + "/cut.radani"));
    // a corrupt checkpoint is refused the same way
    std::string bytes = slurp(d + "/cut.radani.partial");
    bytes[bytes.size() / 2] ^= 0x55;
    write_text(d + "/cut.radani.partial", bytes);
    const CliRun c = mflm({"solve", "scene.gltf", "-o", "cut.radani", "--lines", "400k", "--resume"}, d);
    EXPECT_EQ(c.code, 2) << c.err;
    EXPECT_NE(c.last_line().find("corrupt checkpoint"), std::string::npos) << c.err;
}

}  // namespace
}  // namespace mflm::testing
