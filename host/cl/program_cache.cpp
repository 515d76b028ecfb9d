// program_cache.cpp — the on-disk binaries of built programs.
#include "cl/program_cache.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "util/atomic_file.h"
#include "util/bytes.h"
#include "util/user_cache.h"

namespace mflm {

std::string program_cache_dir() {
    if (const char* own = std::getenv("MFLM_KERNEL_CACHE"))
        return std::string(own) == "off" ? std::string() : std::string(own);
    return user_cache_dir("mflm/kernels");
}

std::string program_cache_path(const std::string& dir, const std::string& label, const cl::Device& device,
                               const std::string& source, const std::string& options) {
    std::uint64_t h = fnv1a(reinterpret_cast<const unsigned char*>(source.data()), source.size());
    cl::Platform platform(device.getInfo<CL_DEVICE_PLATFORM>());
    for (const std::string& s : {options, device.getInfo<CL_DEVICE_NAME>(), device.getInfo<CL_DEVICE_VERSION>(),
                                 device.getInfo<CL_DRIVER_VERSION>(), platform.getInfo<CL_PLATFORM_NAME>(),
                                 platform.getInfo<CL_PLATFORM_VERSION>()}) {
        const char sep = '\0';
        fnv1a_mix(h, &sep, 1);
        fnv1a_mix(h, s.data(), s.size());
    }
    std::string name = std::filesystem::path(label).stem().string();
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
    return dir + "/" + name + "-" + hex + ".bin";
}

std::optional<std::vector<unsigned char>> read_cached_program(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) return std::nullopt;
    if (bytes.empty()) return std::nullopt;
    return bytes;
}

void keep_program(const std::string& path, const cl::Program& program) {
    try {
        const std::vector<std::vector<unsigned char>> binaries = program.getInfo<CL_PROGRAM_BINARIES>();
        if (binaries.size() != 1 || binaries[0].empty()) return;
        std::error_code ec;
        std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
        if (ec) return;
        write_file_atomically(path, binaries[0]);
    } catch (const std::exception&) {
        // a read-only or full disk: the next process builds from source again
    }
}

}  // namespace mflm
