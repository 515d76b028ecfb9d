// cl_context.h — a thin RAII layer over the OpenCL C++ bindings: device choice, program build
// with the log in the error, typed buffers, one in-order queue.
#pragma once
#define CL_HPP_TARGET_OPENCL_VERSION 120
#define CL_HPP_MINIMUM_OPENCL_VERSION 120
#define CL_HPP_ENABLE_EXCEPTIONS
#include <CL/opencl.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mflm {

// Before the process's first OpenCL call (PoCL reads it once, when its platform starts): PoCL's
// CPU device runs `threads` threads, or with 0 the CPUs this process may use (util/cpus.h) when
// they are fewer than those online (a cgroup's quota, which PoCL does not count). A value the
// environment holds already stays.
void set_cpu_device_threads(int threads);

// A device and its queue. `spec` chooses the device: "" or "default" (the first CPU device,
// else the first device), "cpu", "gpu", "P:D" (platform and device index, as `mflm devices`
// lists them) or a case-insensitive part of the device or platform name.
class ClContext {
public:
    explicit ClContext(const std::string& spec = "");

    // Builds an embedded program (kernels/NAME.cl) once; a failure throws with the build log.
    cl::Program program(const std::string& name);
    // Builds OpenCL C source with the options every program gets, or loads the binary an earlier
    // build of the same source, options and device kept (program_cache.h); a failure throws
    // InternalError carrying the build log. `label` names the source in the message.
    cl::Program build_program(const std::string& label, const std::string& source);
    // How many programs came from kept binaries.
    int programs_from_cache() const { return programs_from_cache_; }

    std::string device_name() const;
    const cl::Context& context() const { return context_; }
    cl::CommandQueue& queue() { return queue_; }
    const cl::Device& device() const { return device_; }

    // Every platform and device, one per line, "P:D  platform / device (type)".
    static std::vector<std::string> list_devices();

    // Keeps c's device, queue and programs open to the end of the process, never released: for a
    // process about to end (the CLI, which ends with std::_Exit), where PoCL's teardown (freeing
    // every program's LLVM module) would cost a small solve about 10 ms for nothing.
    static void leave_open(ClContext&& c);

private:
    cl::Device device_;
    cl::Context context_;
    cl::CommandQueue queue_;
    std::vector<std::pair<std::string, cl::Program>> programs_;  // built once per context
    int programs_from_cache_ = 0;
};

// A device buffer of T. Sizes are in elements; resize() only grows.
template <class T>
class DeviceBuffer {
public:
    DeviceBuffer() = default;
    DeviceBuffer(ClContext& cl, std::size_t n, cl_mem_flags flags = CL_MEM_READ_WRITE)
        : cl_(&cl), flags_(flags) {
        reserve(n);
    }
    void reserve(std::size_t n) {
        if (n <= capacity_ && capacity_ > 0) return;
        capacity_ = n > 0 ? n : 1;
        buffer_ = cl::Buffer(cl_->context(), flags_, capacity_ * sizeof(T));
    }
    void upload(const T* data, std::size_t n) {
        reserve(n);
        if (n > 0) cl_->queue().enqueueWriteBuffer(buffer_, CL_TRUE, 0, n * sizeof(T), data);
    }
    void upload(const std::vector<T>& v) { upload(v.data(), v.size()); }
    void download(T* data, std::size_t n) {
        if (n > 0) cl_->queue().enqueueReadBuffer(buffer_, CL_TRUE, 0, n * sizeof(T), data);
    }
    // Zeroes the first n elements.
    void zero(std::size_t n) {
        reserve(n);
        if (n > 0) cl_->queue().enqueueFillBuffer(buffer_, std::uint8_t(0), 0, n * sizeof(T));
    }
    // Maps the first n elements for reading (no copy on a CPU device), gives them to f(const T*)
    // and unmaps, also when f throws.
    template <class F>
    void read_mapped(std::size_t n, F&& f) {
        if (n == 0) return f(static_cast<const T*>(nullptr));
        void* p = cl_->queue().enqueueMapBuffer(buffer_, CL_TRUE, CL_MAP_READ, 0, n * sizeof(T));
        struct Unmap {
            cl::CommandQueue& q;
            const cl::Buffer& b;
            void* p;
            ~Unmap() { clEnqueueUnmapMemObject(q(), b(), p, 0, nullptr, nullptr); }
        } unmap{cl_->queue(), buffer_, p};
        f(static_cast<const T*>(p));
    }
    const cl::Buffer& get() const { return buffer_; }
    std::size_t capacity() const { return capacity_; }

private:
    ClContext* cl_ = nullptr;
    cl_mem_flags flags_ = CL_MEM_READ_WRITE;
    std::size_t capacity_ = 0;
    cl::Buffer buffer_;
};

}  // namespace mflm
