// kernel_args.cpp — parameter names and types checked against clGetKernelArgInfo.
#include "cl/kernel_args.h"

#include "util/error.h"

namespace mflm {
namespace {

// The driver's type name without qualifiers or spaces: "uint", "MfHit*".
std::string bare_type(std::string t) {
    for (const char* q : {"const ", "volatile ", "restrict "})
        for (std::size_t at; (at = t.find(q)) != std::string::npos;) t.erase(at, std::string(q).size());
    std::string out;
    for (char ch : t)
        if (ch != ' ' && ch != '\0') out += ch;
    return out;
}

}  // namespace

BoundKernel::BoundKernel(const cl::Program& program, const std::string& kernel,
                         std::vector<std::string> names)
    : kernel_(program, kernel.c_str()), kernel_name_(kernel), names_(std::move(names)) {
    const cl_uint n = kernel_.getInfo<CL_KERNEL_NUM_ARGS>();
    if (n != names_.size())
        throw InternalError("kernel " + kernel_name_ + " takes " + std::to_string(n) +
                            " arguments, the host declares " + std::to_string(names_.size()));
    for (cl_uint i = 0; i < n; ++i) {
        std::string name, type;
        try {
            name = kernel_.getArgInfo<CL_KERNEL_ARG_NAME>(i);
            type = kernel_.getArgInfo<CL_KERNEL_ARG_TYPE_NAME>(i);
        } catch (const cl::Error&) {  // CL_KERNEL_ARG_INFO_NOT_AVAILABLE: trust the names
            types_.clear();
            return;
        }
        while (!name.empty() && name.back() == '\0') name.pop_back();
        if (name != names_[i])
            throw InternalError("kernel " + kernel_name_ + ": argument " + std::to_string(i) +
                                " is '" + name + "', the host declares '" + names_[i] + "'");
        types_.push_back(bare_type(type));
    }
}

unsigned BoundKernel::index(const std::string& name) const {
    for (std::size_t i = 0; i < names_.size(); ++i)
        if (names_[i] == name) return static_cast<unsigned>(i);
    throw InternalError("kernel " + kernel_name_ + " has no argument '" + name + "'");
}

void BoundKernel::check_type(unsigned i, const char* cxx, std::size_t size) const {
    if (types_.empty()) return;
    const std::string& t = types_[i];
    const bool pointer = !t.empty() && t.back() == '*';
    const bool fits = std::string(cxx) == "*" ? pointer : t == cxx;
    if (!fits)
        throw InternalError("kernel " + kernel_name_ + ": argument '" + names_[i] + "' is " + t +
                            ", the host binds " + (std::string(cxx) == "*" ? "a buffer" : cxx) +
                            " (" + std::to_string(size) + " bytes)");
}

}  // namespace mflm
