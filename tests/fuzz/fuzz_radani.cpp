// fuzz_radani.cpp — libFuzzer harness for the .radani reader and the stats summary.
#include "fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    mflm::fuzz::radani_target(data, size);
    return 0;
}
