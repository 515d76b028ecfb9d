# tests/fuzz — libFuzzer harnesses (clang, -DMFLM_FUZZ=ON); scripts/fuzz.sh builds and runs them.
foreach(target scene radani)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE mflm_core mflm_flags)
  target_include_directories(fuzz_${target} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
