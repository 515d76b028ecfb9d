// fuzz_scene.cpp — libFuzzer harness for the glTF scene loader and the patch mesher.
#include "fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    mflm::fuzz::scene_target(data, size);
    return 0;
}
