// test_program_cache.cpp — kept program binaries: a later context loads what an earlier one
// built, runs it to the same bits, keeps checking arguments by name, and builds anew from source
// when a kept file is damaged.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "cl/kernel_args.h"
#include "cl/program_cache.h"
#include "engine/line_params.h"
#include "util/error.h"
#include "support/test_util.h"

using namespace mflm;
using namespace mflm::testing;

namespace {

// Lines first .. first + n - 1 from the global_lines kernel of `cl`, against the reference.
int line_mismatches(ClContext& cl, const MfLineParams& prm) {
    BoundKernel k(cl.program("global_lines"), "global_lines", {"prm", "first_line", "n", "out"});
    const std::uint32_t n = 4096;
    const std::uint64_t first = 777;
    DeviceBuffer<MfLineParams> d_prm(cl, 1, CL_MEM_READ_ONLY);
    d_prm.upload(&prm, 1);
    DeviceBuffer<MfLine> d_out(cl, n);
    k.set("prm", d_prm.get()).set("first_line", static_cast<cl_ulong>(first)).set("n", n).set("out", d_out.get());
    cl.queue().enqueueNDRangeKernel(k.kernel(), cl::NullRange, cl::NDRange(n));
    std::vector<MfLine> got(n);
    d_out.download(got.data(), n);
    int bad = 0;
    for (std::uint32_t i = 0; i < n; ++i) {
        const MfLine ref = mf_global_line(&prm, first + i);
        bad += std::memcmp(&ref, &got[i], sizeof(MfLine)) != 0;
    }
    return bad;
}

// Sets an environment variable for the scope, restoring it after.
struct ScopedEnv {
    std::string name, old;
    bool had;
    ScopedEnv(const char* n, const std::string& v) : name(n), had(std::getenv(n) != nullptr) {
        if (had) old = std::getenv(n);
        ::setenv(n, v.c_str(), 1);
    }
    ~ScopedEnv() { had ? ::setenv(name.c_str(), old.c_str(), 1) : ::unsetenv(name.c_str()); }
};

}  // namespace

TEST(ProgramCache, ALaterContextLoadsTheKeptBinaryAndRunsItAlike) {
    const std::string dir = temp_path("kernel_cache_test");
    std::filesystem::remove_all(dir);
    ScopedEnv env("MFLM_KERNEL_CACHE", dir);
    PatchScene ps = prepared(test1_room(2), "k_cache.gltf", 0.5f);
    const MfLineParams prm = line_params(ps, 4242);

    ClContext first("");
    EXPECT_EQ(line_mismatches(first, prm), 0);
    EXPECT_EQ(first.programs_from_cache(), 0) << "a fresh cache holds nothing";
    std::vector<std::filesystem::path> kept;
    for (const auto& e : std::filesystem::directory_iterator(dir)) kept.push_back(e.path());
    ASSERT_EQ(kept.size(), 1u) << "the built program's binary is kept";

    ClContext second("");
    EXPECT_EQ(line_mismatches(second, prm), 0);
    EXPECT_EQ(second.programs_from_cache(), 1);
    // arguments are still checked by name on a loaded binary
    EXPECT_THROW(BoundKernel(second.program("global_lines"), "global_lines", {"prm", "n", "first_line", "out"}),
                 InternalError);

    // a damaged file is built anew from source, and replaced
    { std::ofstream(kept[0], std::ios::binary | std::ios::trunc) << "not a program"; }
    ClContext third("");
    EXPECT_EQ(line_mismatches(third, prm), 0);
    EXPECT_EQ(third.programs_from_cache(), 0);
    EXPECT_GT(std::filesystem::file_size(kept[0]), 100u);

    // "off" keeps nothing
    ScopedEnv off("MFLM_KERNEL_CACHE", "off");
    EXPECT_EQ(program_cache_dir(), "");
}
