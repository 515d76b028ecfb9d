// glb_writer.h — a glTF 2.0 binary (.glb) assembled in memory: the JSON document and one binary
// buffer, each accessor with a view of its own, 4-byte aligned as the format requires.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace mflm {

class GlbWriter {
public:
    // glTF's component types and buffer view targets
    static constexpr int kUnsignedShort = 5123, kUnsignedInt = 5125, kFloat = 5126;
    static constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

    GlbWriter();
    nlohmann::json& doc() { return doc_; }

    // `count` elements of `type` ("SCALAR", "VEC3", "MAT4") of `component` at `data` as a new
    // view (target 0: none) and accessor; returns the accessor's index. min and max, when given,
    // are the accessor's (POSITION needs them).
    int add_accessor(const void* data, std::size_t count, int component, const char* type, int target,
                     const nlohmann::json& min = nullptr, const nlohmann::json& max = nullptr);
    // a name in extensionsUsed (once)
    void use_extension(const char* name);

    // The file: header, JSON chunk (space-padded), BIN chunk (zero-padded).
    std::vector<unsigned char> bytes() const;

private:
    nlohmann::json doc_;
    std::vector<unsigned char> bin_;
};

}  // namespace mflm
