// image_module.cpp — finding and loading libmflm_images.so on first use (dlopen), once.
#include "io/image_module.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "util/error.h"

namespace mflm {
namespace {

namespace fs = std::filesystem;

// The folders to look in, in order: beside the running program, above it (tests and benchmarks
// run from build/tests/), the build folder this code was compiled in.
std::vector<fs::path> module_folders() {
    std::vector<fs::path> dirs;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        dirs.push_back(exe.parent_path());
        dirs.push_back(exe.parent_path().parent_path());
    }
#ifdef MFLM_BUILD_DIR
    dirs.push_back(fs::path(MFLM_BUILD_DIR));
#endif
    return dirs;
}

const ImageModuleApi* load(std::string* tried) {
    std::vector<fs::path> candidates;
    if (const char* env = std::getenv("MFLM_IMAGE_MODULE"); env && *env) {
        std::error_code ec;  // (absolute: dlopen would look a bare name up in the library path)
        const fs::path given = fs::absolute(env, ec);
        candidates.push_back(ec ? fs::path(env) : given);
    }
    else
        for (const fs::path& d : module_folders()) candidates.push_back(d / MFLM_IMAGE_MODULE_FILE);
    for (const fs::path& c : candidates) {
        std::error_code ec;
        if (!fs::exists(c, ec)) {
            *tried += "\n  " + c.string() + " (absent)";
            continue;
        }
        void* handle = dlopen(c.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            *tried += "\n  " + c.string() + " (" + dlerror() + ")";
            continue;
        }
        using Entry = const ImageModuleApi* (*)();
        auto entry = reinterpret_cast<Entry>(dlsym(handle, MFLM_IMAGE_MODULE_ENTRY));
        const ImageModuleApi* api = entry ? entry() : nullptr;
        if (api && api->version == kImageModuleVersion) return api;  // kept loaded to the end
        *tried += "\n  " + c.string() + " (not this version's image module)";
        dlclose(handle);
    }
    return nullptr;
}

}  // namespace

const ImageModuleApi& image_module() {
    static std::once_flag once;
    static const ImageModuleApi* api = nullptr;
    static std::string tried;
    std::call_once(once, [] { api = load(&tried); });
    if (!api)
        throw EnvironmentError(std::string("cannot load the image module " MFLM_IMAGE_MODULE_FILE
                                           " (images are read and written through it); looked at:") +
                               tried + "\nbuild it (cmake --build) or point MFLM_IMAGE_MODULE at it");
    return *api;
}

}  // namespace mflm
