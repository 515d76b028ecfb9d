// kernel_args.h — a kernel and its arguments bound by name. Each kernel's parameter names are
// declared once, in the kernel's order, where the kernel is created; the driver's own account of
// the kernel (clGetKernelArgInfo, the programs being built with -cl-kernel-arg-info) is checked
// against them, and against the C++ type of every scalar bound, so an argument inserted in a
// kernel, or two neighbouring uints swapped, fails at once instead of running silently wrong.
#pragma once
#include <string>
#include <vector>

#include "cl/cl_context.h"

namespace mflm {

class BoundKernel {
public:
    BoundKernel() = default;
    // Throws InternalError when the kernel's parameters, as the driver reports them, are not
    // `names` (where the driver reports none, the names are taken on trust).
    BoundKernel(const cl::Program& program, const std::string& kernel, std::vector<std::string> names);

    // Sets parameter `name`: a device buffer (cl_mem) for a pointer parameter, else a scalar of
    // the parameter's own OpenCL type (cl_uint for uint, cl_ulong for ulong, float for float).
    template <class T>
    BoundKernel& set(const std::string& name, const T& value) {
        const unsigned i = index(name);
        check_type(i, scalar_name(value), sizeof(T));
        kernel_.setArg(i, value);
        return *this;
    }

    cl::Kernel& kernel() { return kernel_; }
    const std::string& name() const { return kernel_name_; }

private:
    unsigned index(const std::string& name) const;
    void check_type(unsigned i, const char* cxx, std::size_t size) const;
    static const char* scalar_name(const cl_mem&) { return "*"; }
    static const char* scalar_name(const cl::Buffer&) { return "*"; }
    static const char* scalar_name(const cl_uint&) { return "uint"; }
    static const char* scalar_name(const cl_int&) { return "int"; }
    static const char* scalar_name(const cl_ulong&) { return "ulong"; }
    static const char* scalar_name(const float&) { return "float"; }

    cl::Kernel kernel_;
    std::string kernel_name_;
    std::vector<std::string> names_;
    std::vector<std::string> types_;  // the driver's type names; empty when it gives none
};

}  // namespace mflm
