// kernel_sources.h — the OpenCL programs embedded at build time (see cmake/embed_kernels.cmake).
#pragma once
#include <string>
#include <vector>

namespace mflm {

struct KernelSource {
    const char* name;  // file name without .cl, e.g. "intersect_static"
    const char* text;  // the source with its shared headers inlined
};

// Every embedded program (generated source).
const std::vector<KernelSource>& kernel_sources();

}  // namespace mflm
