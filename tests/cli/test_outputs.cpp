// test_outputs.cpp — the outputs people use, opened by what nobody here wrote: the movie by
// ffprobe and ffmpeg, the baked glTF by the Khronos validator, the view page by headless Chromium.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli_support.h"
#include "io/image_io.h"

namespace mflm::testing {
namespace {

// The default scene solved once per test (the block slides, the camera moves; 48 frames at 24 fps).
std::string solved_cornell(const std::string& name) {
    const std::string d = work_dir(name);
    const CliRun r = mflm({"solve", std::string(MFLM_SOURCE_DIR) + "/data/cornell_box.gltf", "-o", "cb.radani",
                           "--lines", "200k"}, d);
    EXPECT_EQ(r.code, 0) << r.err;
    return d;
}

// A shell command's exit code and output (stdout and stderr together).
CliRun shell(const std::string& command) {
    CliRun r;
    const std::string out = fs::temp_directory_path() / ("mflm_shell_" + std::to_string(::getpid()) + ".txt");
    const int st = std::system((command + " >" + quote(out) + " 2>&1").c_str());
    r.code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    r.out = slurp(out);
    fs::remove(out);
    return r;
}

nlohmann::json ffprobe_stream(const std::string& movie) {
    const CliRun p = shell("ffprobe -v error -select_streams v:0 -show_entries "
                           "stream=codec_name,pix_fmt,width,height,r_frame_rate,nb_frames -of json " + quote(movie));
    EXPECT_EQ(p.code, 0) << "ffprobe (Debian's ffmpeg; scripts/install_deps.sh installs it): " << p.out;
    const nlohmann::json j = nlohmann::json::parse(p.out, nullptr, false);
    if (j.is_discarded() || !j.contains("streams") || j["streams"].empty()) return nlohmann::json::object();
    return j["streams"][0];
}

// Mean absolute difference of two images of one size, 0..1.
double mean_difference(const std::vector<float>& a, const std::vector<float>& b) {
    EXPECT_EQ(a.size(), b.size());
    double s = 0.0;
    for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) s += std::fabs(double(a[i]) - double(b[i]));
    return s / double(std::max<std::size_t>(1, a.size()));
}

TEST(Movie, Mp4IsH264AtTheFilesFramesAndRateHoldingTheRenderedFrames) {
    const std::string d = solved_cornell("movie");
    const CliRun r = mflm({"render", "cb.radani", "-o", "m", "--format", "mp4", "--size", "320x240"}, d);
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json s = ffprobe_stream(d + "/m/animation.mp4");
    EXPECT_EQ(s.value("codec_name", ""), "h264") << s.dump();
    EXPECT_EQ(s.value("pix_fmt", ""), "yuv420p");
    EXPECT_EQ(s.value("nb_frames", ""), "48");
    EXPECT_EQ(s.value("r_frame_rate", ""), "24/1");
    EXPECT_EQ(s.value("width", 0), 320);
    // frame 20 of the movie is the PNG of frame 20 (up to the codec), and not the PNG of frame 40
    ASSERT_EQ(mflm({"render", "cb.radani", "-o", "p", "--size", "320x240", "--frames", "20"}, d).code, 0);
    ASSERT_EQ(mflm({"render", "cb.radani", "-o", "p", "--size", "320x240", "--frames", "40"}, d).code, 0);
    const CliRun x = shell("ffmpeg -v error -y -i " + quote(d + "/m/animation.mp4") +
                           " -vf select='eq(n\\,20)' -frames:v 1 " + quote(d + "/m20.png"));
    ASSERT_EQ(x.code, 0) << x.out;
    int w = 0, h = 0;
    const std::vector<float> movie20 = read_image(d + "/m20.png", &w, &h);
    const std::vector<float> png20 = read_image(d + "/p/frame_0020.png", &w, &h);
    const std::vector<float> png40 = read_image(d + "/p/frame_0040.png", &w, &h);
    const double same = mean_difference(movie20, png20), other = mean_difference(movie20, png40);
    std::printf("movie frame 20 against PNG frame 20: %.4f, against frame 40: %.4f (mean |difference|)\n", same, other);
    EXPECT_LT(same, 0.02);
    EXPECT_GT(other, 2.0 * same);
}

TEST(Movie, AnOddSizeIsPaddedAndFpsSetsTheRate) {
    const std::string d = solved_cornell("movie_odd");
    const CliRun r = mflm({"render", "cb.radani", "-o", "m", "--format", "mp4", "--size", "161x121", "--fps", "12",
                           "--quality", "28", "--frames", "0-9"}, d);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("padded to 162x122"), std::string::npos) << r.err;
    const nlohmann::json s = ffprobe_stream(d + "/m/animation.mp4");
    EXPECT_EQ(s.value("width", 0), 162) << s.dump();
    EXPECT_EQ(s.value("height", 0), 122);
    EXPECT_EQ(s.value("nb_frames", ""), "10");
    EXPECT_EQ(s.value("r_frame_rate", ""), "12/1");
    const CliRun bad = mflm({"render", "cb.radani", "-o", "q", "--fps", "12"}, d);
    EXPECT_EQ(bad.code, 2);
    EXPECT_NE(bad.last_line().find("--fps"), std::string::npos) << bad.err;
    const CliRun bad_quality = mflm({"render", "cb.radani", "-o", "q", "--quality", "20"}, d);
    EXPECT_EQ(bad_quality.code, 2);
    EXPECT_NE(bad_quality.last_line().find("--quality"), std::string::npos) << bad_quality.err;
    EXPECT_FALSE(fs::exists(d + "/q"));
}

// Ctrl-C during the encode: exit 130, and neither the movie nor its temporary is left.
TEST(Movie, AnInterruptedEncodeLeavesNoFile) {
    const std::string d = solved_cornell("movie_cut");
    fs::create_directories(d + "/m");
    const pid_t pid = spawn_mflm({"render", "cb.radani", "-o", "m", "--format", "mp4", "--size", "1280x960",
                                  "--supersampling", "4", "--threads", "1"}, d);
    auto temporaries = [&] {
        int n = 0;
        for (const auto& e : fs::directory_iterator(d + "/m")) n += e.path().filename().string().rfind("animation.tmp.", 0) == 0;
        return n;
    };
    const auto t0 = std::chrono::steady_clock::now();
    while (temporaries() == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ASSERT_GT(temporaries(), 0) << "the encode never started: " << slurp(d + "/stderr_bg.txt");
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // a few frames into the encode
    kill(pid, SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    const std::string err = slurp(d + "/stderr_bg.txt");
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) GTEST_SKIP() << "the render finished before the signal came";
    ASSERT_TRUE(WIFEXITED(status)) << "killed by the signal instead of stopping: " << err;
    EXPECT_EQ(WEXITSTATUS(status), 130) << err;
    EXPECT_NE(err.find("no movie written"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(d + "/m/animation.mp4"));
    EXPECT_EQ(temporaries(), 0);
}

// A .glb's JSON and binary chunk, and an accessor's floats or integers.
struct Glb {
    nlohmann::json doc;
    std::string bin;
    explicit Glb(const std::string& path) {
        const std::string f = slurp(path);
        std::uint32_t head[5] = {0};
        EXPECT_GE(f.size(), 20u);
        if (f.size() < 20) return;
        std::memcpy(head, f.data(), 20);
        EXPECT_EQ(head[0], 0x46546C67u);
        doc = nlohmann::json::parse(f.substr(20, head[3]));
        const std::size_t at = 20 + head[3];
        if (f.size() >= at + 8) bin = f.substr(at + 8);
    }
    template <class T>
    std::vector<T> read(int accessor) const {
        const nlohmann::json& a = doc["accessors"][std::size_t(accessor)];
        const nlohmann::json& v = doc["bufferViews"][a["bufferView"].get<std::size_t>()];
        const std::size_t width = a["type"] == "VEC3" ? 3 : 1;
        std::vector<T> out(a["count"].get<std::size_t>() * width);
        std::memcpy(out.data(), bin.data() + v["byteOffset"].get<std::size_t>(), out.size() * sizeof(T));
        return out;
    }
    const nlohmann::json& primitive(std::size_t mesh) const { return doc["meshes"][mesh]["primitives"][0]; }
};

std::string node_tool(const std::string& script) { return quote(std::string(MFLM_BROWSER_NPM) + "/" + script); }

TEST(Export, FramesPassTheKhronosValidatorAndTheirColoursFollowTheLight) {
    const std::string d = solved_cornell("export");
    const CliRun r = mflm({"export", "cb.radani", "-o", "g"}, d);
    ASSERT_EQ(r.code, 0) << r.err;
    ASSERT_TRUE(fs::exists(d + "/g/frame_0047.glb"));
    ASSERT_STRNE(MFLM_BROWSER_NPM, "") << "the test packages (tests/browser/package.json) did not install from npm";
    const CliRun v = shell("node " + node_tool("validate.mjs") + " " + quote(d + "/g/frame_0000.glb") + " " +
                           quote(d + "/g/frame_0030.glb") + " " + quote(d + "/g/frame_0047.glb"));
    std::printf("%s", v.out.c_str());
    EXPECT_EQ(v.code, 0) << v.out;

    const Glb a(d + "/g/frame_0000.glb"), b(d + "/g/frame_0030.glb");
    ASSERT_EQ(a.doc["meshes"].size(), b.doc["meshes"].size());
    std::size_t vertices = 0, indices = 0, changed = 0, moved_nodes = 0;
    for (std::size_t m = 0; m < a.doc["meshes"].size(); ++m) {
        const nlohmann::json& pa = a.primitive(m)["attributes"];
        const std::vector<float> ca = a.read<float>(pa["COLOR_0"]), ra = a.read<float>(pa["_RADIANCE"]);
        const std::vector<float> cb = b.read<float>(b.primitive(m)["attributes"]["COLOR_0"]);
        ASSERT_EQ(ca.size(), cb.size());
        for (std::size_t i = 0; i < ca.size(); ++i) {
            ASSERT_GE(ca[i], 0.0f);
            ASSERT_LE(ca[i], 1.0f);
            ASSERT_EQ(ca[i], std::min(1.0f, ra[i])) << "COLOR_0 is the radiance clamped (--exposure 1)";
            changed += std::fabs(ca[i] - cb[i]) > 1.0f / 255.0f;
        }
        vertices += ca.size() / 3;
        indices += a.doc["accessors"][a.primitive(m)["indices"].get<std::size_t>()]["count"].get<std::size_t>();
    }
    for (std::size_t n = 0; n < a.doc["nodes"].size(); ++n)
        moved_nodes += a.doc["nodes"][n].value("matrix", nlohmann::json()) != b.doc["nodes"][n].value("matrix", nlohmann::json());
    std::printf("%zu vertices for %zu triangle corners; %zu colour channels changed from frame 0 to 30; %zu nodes moved\n",
                vertices, indices, changed, moved_nodes);
    EXPECT_LT(2 * vertices, indices) << "the patches' corners share vertices";
    EXPECT_GT(changed, vertices / 50) << "the block moves: the light changes";
    EXPECT_GE(moved_nodes, 2u) << "the block's node and the camera's move";

    const CliRun brighter = mflm({"export", "cb.radani", "-o", "g2", "--exposure", "4", "--frames", "30"}, d);
    ASSERT_EQ(brighter.code, 0) << brighter.err;
    EXPECT_FALSE(fs::exists(d + "/g2/frame_0029.glb"));
    const Glb c(d + "/g2/frame_0030.glb");
    const std::vector<float> cc = c.read<float>(c.primitive(0)["attributes"]["COLOR_0"]);
    const std::vector<float> rc = c.read<float>(c.primitive(0)["attributes"]["_RADIANCE"]);
    for (std::size_t i = 0; i < cc.size(); ++i) ASSERT_EQ(cc[i], std::min(1.0f, 4.0f * rc[i]));
}

// Blender's importer opens an exported frame: every mesh, every vertex, the camera, the colours.
// Skipped where Blender is absent (Debian's blender is not among the test dependencies: 300 MB).
TEST(Export, BlendersImporterOpensAFrame) {
    if (shell("command -v blender").code != 0) GTEST_SKIP() << "no blender on the PATH (apt-get install blender python3-numpy)";
    const std::string d = solved_cornell("export_blender");
    ASSERT_EQ(mflm({"export", "cb.radani", "-o", "g", "--frames", "12"}, d).code, 0);
    const CliRun b = shell("blender -b --factory-startup --python " + quote(std::string(MFLM_SOURCE_DIR) + "/tests/cli/blender_import.py") +
                           " -- " + quote(d + "/g/frame_0012.glb"));
    const std::size_t at = b.out.find("BLENDER_IMPORT ");
    ASSERT_NE(at, std::string::npos) << b.out;
    std::istringstream line(b.out.substr(at + 15));
    std::size_t meshes = 0, vertices = 0, cameras = 0;
    std::string colours;
    line >> meshes >> vertices >> cameras >> colours;
    const Glb g(d + "/g/frame_0012.glb");
    std::size_t ours = 0;
    for (std::size_t m = 0; m < g.doc["meshes"].size(); ++m)
        ours += g.doc["accessors"][g.primitive(m)["attributes"]["POSITION"].get<std::size_t>()]["count"].get<std::size_t>();
    std::printf("Blender imported %zu meshes, %zu vertices (ours %zu), %zu cameras, colours %s\n", meshes, vertices, ours,
                cameras, colours.c_str());
    EXPECT_EQ(meshes, g.doc["meshes"].size());
    EXPECT_EQ(vertices, ours);
    EXPECT_EQ(cameras, 1u);
    EXPECT_NE(colours, "-");
}

// view_check.mjs on the page in `page` (headless Chromium: it draws, plays, walks), shots to `shots`_*.png;
// the test skipped where there is no Chromium.
void check_page_in_chromium(const std::string& page, const std::string& shots) {
    ASSERT_STRNE(MFLM_BROWSER_NPM, "") << "the test packages (tests/browser/package.json) did not install from npm";
    const CliRun c = shell("node " + node_tool("view_check.mjs") + " " + quote(page) + " " + quote(shots));
    std::printf("%s", c.out.c_str());
    if (c.code == 77) GTEST_SKIP() << "no Chromium (Debian's chromium package): " << c.out;
    EXPECT_EQ(c.code, 0) << c.out;
}

TEST(View, PageDrawsAndPlaysInHeadlessChromium) {
    const std::string d = solved_cornell("view");
    const CliRun r = mflm({"view", "cb.radani", "-o", "page"}, d);
    ASSERT_EQ(r.code, 0) << r.err;
    for (const char* f : {"index.html", "viewer.js", "scene.glb", "frames.json", "three/three.module.min.js"})
        EXPECT_TRUE(fs::exists(d + "/page/" + f)) << f;
    const nlohmann::json info = nlohmann::json::parse(slurp(d + "/page/frames.json"));
    ASSERT_EQ(info["chunks"].size(), 1u);  // 48 frames: one frame file
    // the sliding block's matrix in the frame file at frame 30: its node's matrix in export's frame 30
    const std::string frames = slurp(d + "/page/" + info["chunks"][0]["file"].get<std::string>());
    ASSERT_EQ(mflm({"export", "cb.radani", "-o", "g30", "--frames", "30"}, d).code, 0);
    const Glb g(d + "/g30/frame_0030.glb");
    std::size_t moving = 0;
    for (const auto& m : info["meshes"]) {
        if (m["matrix"].is_null()) continue;
        ++moving;
        float mat[16];
        std::memcpy(mat, frames.data() + 30 * info["frameStride"].get<std::size_t>() + m["matrix"]["offset"].get<std::size_t>(),
                    sizeof mat);
        const auto node = std::find_if(g.doc["nodes"].begin(), g.doc["nodes"].end(),
                                       [&](const nlohmann::json& n) { return n.value("name", "") == m["label"]; });
        ASSERT_NE(node, g.doc["nodes"].end()) << m["label"];
        for (int i = 0; i < 16; ++i) EXPECT_NEAR(mat[i], (*node)["matrix"][i].get<double>(), 1e-6) << m["label"] << " " << i;
    }
    EXPECT_GE(moving, 1u) << "the sliding block";
    check_page_in_chromium(d + "/page", d + "/shot");
}

TEST(View, PlaysAcrossItsFrameFiles) {
    // a skinned room at 48 fps: 119 frames, so two frame files (64 frames at most each), the skin's
    // positions in every frame's block; a folder that held another view keeps none of its frames
    // (nor a killed view's temporaries), and nothing else
    const std::string d = work_dir("view_chunks");
    const CliRun s = mflm({"solve", std::string(MFLM_SOURCE_DIR) + "/data/test1_room_skinned.gltf", "-o", "sk.radani",
                           "--lines", "20k", "--fps", "48"}, d);
    ASSERT_EQ(s.code, 0) << s.err;
    fs::create_directories(d + "/page");
    const char* stale[] = {"frames.bin", "frames_0badc0de_0000.bin", "frames_0badc0de_0002.bin",
                           "frames_0badc0de_0001.tmp.4242.7.bin"};
    for (const char* f : stale) std::ofstream(d + "/page/" + f) << "old";
    std::ofstream(d + "/page/frames_notes.bin") << "the user's";
    const CliRun r = mflm({"view", "sk.radani", "-o", "page"}, d);
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json info = nlohmann::json::parse(slurp(d + "/page/frames.json"));
    const int n = info["frameCount"];
    ASSERT_GT(n, 64);
    ASSERT_LE(n, 128);
    ASSERT_EQ(info["chunks"].size(), 2u);
    EXPECT_EQ(info["chunks"][1]["first"], 64);
    EXPECT_EQ(info["chunks"][1]["count"], n - 64);
    const std::size_t stride = info["frameStride"];
    EXPECT_EQ(fs::file_size(d + "/page/" + info["chunks"][0]["file"].get<std::string>()), 64 * stride);
    EXPECT_EQ(fs::file_size(d + "/page/" + info["chunks"][1]["file"].get<std::string>()), std::size_t(n - 64) * stride);
    std::size_t positioned = 0;
    for (const auto& m : info["meshes"]) positioned += !m["positions"].is_null();
    EXPECT_GT(positioned, 0u) << "the skin's positions";
    for (const char* f : stale) EXPECT_FALSE(fs::exists(d + "/page/" + f)) << f;
    EXPECT_TRUE(fs::exists(d + "/page/frames_notes.bin"));
    check_page_in_chromium(d + "/page", d + "/shot");
}

TEST(View, FollowsTheCameraNamed) {
    // the default scene with a second camera, "side", standing still
    std::ifstream in(std::string(MFLM_SOURCE_DIR) + "/data/cornell_box.gltf");
    nlohmann::json j = nlohmann::json::parse(in);
    j["nodes"].push_back({{"name", "side"}, {"camera", 0}, {"translation", {0.5, 0.3, -1.0}}});
    j["scenes"][0]["nodes"].push_back(j["nodes"].size() - 1);
    const std::string d = work_dir("view_camera");
    std::ofstream(d + "/two_cameras.gltf") << j.dump();
    ASSERT_EQ(mflm({"solve", "two_cameras.gltf", "-o", "tc.radani", "--lines", "20k", "--frames", "0-2"}, d).code, 0);
    auto page_camera = [&](const std::string& dir) {
        return nlohmann::json::parse(slurp(d + "/" + dir + "/frames.json"))["camera"];
    };
    ASSERT_EQ(mflm({"view", "tc.radani", "-o", "first"}, d).code, 0);
    EXPECT_EQ(page_camera("first")["name"], "camera");  // the file's first
    const CliRun side = mflm({"view", "tc.radani", "-o", "side", "--camera", "side"}, d);
    ASSERT_EQ(side.code, 0) << side.err;
    const nlohmann::json c = page_camera("side");
    EXPECT_EQ(c["name"], "side");
    ASSERT_EQ(c["matrices"].size(), 3u);
    for (const auto& m : c["matrices"]) {  // camera to world, column-major: the node's place at every frame
        EXPECT_NEAR(m[12].get<double>(), 0.5, 1e-5);
        EXPECT_NEAR(m[13].get<double>(), 0.3, 1e-5);
        EXPECT_NEAR(m[14].get<double>(), -1.0, 1e-5);
    }
    const CliRun none = mflm({"view", "tc.radani", "-o", "none", "--camera", "top"}, d);
    EXPECT_EQ(none.code, 2);
    EXPECT_NE(none.err.find("camera 'top'"), std::string::npos) << none.err;
    EXPECT_NE(none.err.find("camera, side"), std::string::npos) << none.err;
    EXPECT_FALSE(fs::exists(d + "/none/index.html"));
}

}  // namespace
}  // namespace mflm::testing
