// fuzz_targets.h — what the fuzzers feed their bytes to, shared with the unit test that replays
// the kept corpus: every outcome but a clean InputError escapes as a finding.
#pragma once
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "engine/patch_scene.h"
#include "io/radani.h"
#include "io/stats_json.h"
#include "scene/gltf_scene.h"
#include "util/error.h"

namespace mflm::fuzz {

// Bytes as a .gltf (JSON) or .glb (they start with "glTF"), loaded and meshed into patches.
// Returns true when the scene was accepted.
inline bool scene_target(const std::uint8_t* data, std::size_t size) {
    const std::vector<unsigned char> bytes(data, data + size);
    const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    try {
        // relative URIs point into a folder that does not exist: the fuzzer reads no files
        Scene scene = load_gltf_scene_from_memory(
            bytes, binary ? "/nonexistent/fuzz.glb" : "/nonexistent/fuzz.gltf", binary);
        FrameRange frames = default_frames(scene, 24.0f);
        frames.last = std::min(frames.last, frames.first + 2);
        prepare_patch_scene(scene, frames, 0.0f);  // the default patch size: bounded meshing
        return true;
    } catch (const InputError&) {
        return false;
    }
}

// Bytes as a .radani file, read and summarised as `mflm stats --json --patches` does.
inline bool radani_target(const std::uint8_t* data, std::size_t size) {
    const std::vector<unsigned char> bytes(data, data + size);
    try {
        RadiosityAnimation r = read_radani_from_memory(bytes, "fuzz.radani");
        (void)stats_json(r, true);
        return true;
    } catch (const InputError&) {
        return false;
    }
}

}  // namespace mflm::fuzz
