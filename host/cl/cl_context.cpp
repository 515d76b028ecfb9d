// cl_context.cpp — device selection and program builds for the OpenCL layer.
#include "cl/cl_context.h"

#include "cl/pocl_tidy.h"
#include "cl/program_cache.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "cl/kernel_sources.h"
#include "util/cpus.h"
#include "util/error.h"

namespace mflm {
namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

std::vector<cl::Platform> platforms_or_throw() {
    std::vector<cl::Platform> platforms;
    cl_int err = CL_SUCCESS;
    try {
        err = cl::Platform::get(&platforms);
    } catch (const cl::Error& e) {  // the ICD loader found no driver (-1001)
        err = e.err();
    }
    if (err != CL_SUCCESS || platforms.empty())
        throw EnvironmentError(
            "no OpenCL platform found: install an OpenCL driver, e.g. `apt-get install "
            "pocl-opencl-icd` for the CPU");
    return platforms;
}

std::vector<cl::Device> devices_of(const cl::Platform& p) {
    std::vector<cl::Device> devices;
    try {
        p.getDevices(CL_DEVICE_TYPE_ALL, &devices);
    } catch (const cl::Error&) {
        devices.clear();  // a platform without devices
    }
    return devices;
}

}  // namespace

void set_cpu_device_threads(int threads) {
    const int n = threads > 0 ? threads : usable_cpus();
    if (threads > 0 || n < int(std::thread::hardware_concurrency()))
        ::setenv("POCL_MAX_PTHREAD_COUNT", std::to_string(n).c_str(), 0);
}

void ClContext::leave_open(ClContext&& c) {
    static std::vector<ClContext*> open;  // (the pointers only: what they hold is never released)
    open.push_back(new ClContext(std::move(c)));
}

std::vector<std::string> ClContext::list_devices() {
    std::vector<std::string> out;
    auto platforms = platforms_or_throw();
    for (std::size_t p = 0; p < platforms.size(); ++p) {
        auto devices = devices_of(platforms[p]);
        for (std::size_t d = 0; d < devices.size(); ++d) {
            cl_device_type type = devices[d].getInfo<CL_DEVICE_TYPE>();
            std::string kind = (type & CL_DEVICE_TYPE_GPU)   ? "gpu"
                               : (type & CL_DEVICE_TYPE_CPU) ? "cpu"
                                                             : "other";
            out.push_back(std::to_string(p) + ":" + std::to_string(d) + "  " +
                          platforms[p].getInfo<CL_PLATFORM_NAME>() + " / " +
                          devices[d].getInfo<CL_DEVICE_NAME>() + " (" + kind + ")");
        }
    }
    return out;
}

ClContext::ClContext(const std::string& spec_in) {
    const std::string spec = lower(spec_in);
    auto platforms = platforms_or_throw();
    struct Candidate {
        cl::Device device;
        std::size_t p, d;
        std::string name;
        cl_device_type type;
    };
    std::vector<Candidate> all;
    for (std::size_t p = 0; p < platforms.size(); ++p) {
        auto devices = devices_of(platforms[p]);
        for (std::size_t d = 0; d < devices.size(); ++d)
            all.push_back({devices[d], p, d,
                           lower(platforms[p].getInfo<CL_PLATFORM_NAME>() + " " +
                                 devices[d].getInfo<CL_DEVICE_NAME>()),
                           devices[d].getInfo<CL_DEVICE_TYPE>()});
    }
    if (all.empty())
        throw EnvironmentError(
            "no OpenCL device found: install an OpenCL driver, e.g. `apt-get install "
            "pocl-opencl-icd` for the CPU");
    const Candidate* chosen = nullptr;
    auto first_of_type = [&](cl_device_type t) -> const Candidate* {
        for (const auto& c : all)
            if (c.type & t) return &c;
        return nullptr;
    };
    if (spec.empty() || spec == "default") {
        chosen = first_of_type(CL_DEVICE_TYPE_CPU);
        if (!chosen) chosen = &all.front();
    } else if (spec == "cpu" || spec == "gpu") {
        chosen = first_of_type(spec == "cpu" ? CL_DEVICE_TYPE_CPU : CL_DEVICE_TYPE_GPU);
    } else if (spec.find(':') != std::string::npos &&
               spec.find_first_not_of("0123456789:") == std::string::npos) {
        std::size_t colon = spec.find(':');
        std::size_t p = std::stoul(spec.substr(0, colon));
        std::size_t d = std::stoul(spec.substr(colon + 1));
        for (const auto& c : all)
            if (c.p == p && c.d == d) chosen = &c;
    } else {
        for (const auto& c : all)
            if (c.name.find(spec) != std::string::npos) {
                chosen = &c;
                break;
            }
    }
    if (!chosen) {
        std::string known;
        for (const auto& line : list_devices()) known += "\n  " + line;
        throw UsageError("no OpenCL device matches '" + spec_in + "'; devices:" + known);
    }
    device_ = chosen->device;
    context_ = cl::Context(device_);
    queue_ = cl::CommandQueue(context_, device_);
    // PoCL's start left another empty temporary in its cache: the stale ones removed on a thread
    // of its own, never waited for (once a day: the first run of a day may unlink thousands, and
    // one that ends first leaves the rest to the next day's); a tidying that fails is no error
    try {
        const std::string platform = cl::Platform(device_.getInfo<CL_DEVICE_PLATFORM>()).getInfo<CL_PLATFORM_NAME>();
        if (platform.find("Portable Computing Language") != std::string::npos)
            std::thread([dir = pocl_cache_dir()] {
                try {
                    tidy_pocl_cache(dir);
                } catch (...) {
                }
            }).detach();
    } catch (...) {
    }
}

std::string ClContext::device_name() const { return device_.getInfo<CL_DEVICE_NAME>(); }

cl::Program ClContext::program(const std::string& name) {
    for (const auto& [n, p] : programs_)
        if (n == name) return p;
    const char* text = nullptr;
    for (const auto& k : kernel_sources())
        if (name == k.name) text = k.text;
    if (!text) throw InternalError("no embedded kernel program named " + name);
    cl::Program program = build_program("kernels/" + name + ".cl", text);
    programs_.emplace_back(name, program);
    return program;
}

cl::Program ClContext::build_program(const std::string& label, const std::string& source) {
    // Exact arithmetic is part of the contract with the C++ reference: no relaxed math, and
    // correctly rounded division and square root where the device offers them.
    std::string options = "-cl-std=CL1.2 -cl-kernel-arg-info";  // kernel_args.h checks names
    cl_device_fp_config fp = device_.getInfo<CL_DEVICE_SINGLE_FP_CONFIG>();
    if (fp & CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT)
        options += " -cl-fp32-correctly-rounded-divide-sqrt";
    // a CPU device's compiler (PoCL's clang) turns __builtin_prefetch into cache hints, where
    // OpenCL's own prefetch() compiles to nothing; other devices get prefetch()
    if (device_.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) options += " -DMF_CPU_PREFETCH=1";
    // the binary an earlier process built from the same source, options and device
    const std::string dir = program_cache_dir();
    const std::string cached = dir.empty() ? std::string() : program_cache_path(dir, label, device_, source, options);
    if (!cached.empty())
        if (const auto binary = read_cached_program(cached)) {
            try {
                cl::Program program(context_, {device_}, cl::Program::Binaries{*binary});
                program.build({device_}, options.c_str());
                ++programs_from_cache_;
                return program;
            } catch (const cl::Error&) {
                // a stale or foreign binary: built from source below, and kept anew
            }
        }
    cl::Program program(context_, source);
    try {
        program.build({device_}, options.c_str());
    } catch (const cl::Error&) {
        std::string log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(device_);
        throw InternalError("OpenCL program " + label + " failed to build on " + device_name() +
                            ":\n" + log);
    }
    if (!cached.empty()) keep_program(cached, program);
    return program;
}

}  // namespace mflm
