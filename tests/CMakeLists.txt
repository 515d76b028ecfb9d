# tests — unit (host code), kernel (kernels against the C++ reference), scenes (analytic answers
# and identities); the benchmark is built here and run by hand.
find_package(GTest REQUIRED)
include(GoogleTest)

set(MFLM_POCL_CACHE ${CMAKE_BINARY_DIR}/pocl-cache)
set(MFLM_TEST_ENV "POCL_CACHE_DIR=${MFLM_POCL_CACHE}")
# the kept kernel binaries (cl/program_cache.h) inside the build tree too (a second property:
# gtest_discover_tests splits a list)
set(MFLM_TEST_ENV_MOD "MFLM_KERNEL_CACHE=set:${CMAKE_BINARY_DIR}/kernel-cache")

function(mflm_test name label)
  add_executable(${name} ${ARGN} support/test_scenes.cpp support/gltf_writer.cpp)
  target_link_libraries(${name} PRIVATE mflm_core GTest::gtest GTest::gtest_main mflm_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE MFLM_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
  # scene builders initialise materials as aggregates, leaving the optional texture out
  target_compile_options(${name} PRIVATE -Wno-missing-field-initializers)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ENVIRONMENT "${MFLM_TEST_ENV}"
                       ENVIRONMENT_MODIFICATION "${MFLM_TEST_ENV_MOD}"
                       DISCOVERY_TIMEOUT 60)
endfunction()

mflm_test(unit_tests unit
  unit/test_parse.cpp unit/test_animation.cpp unit/test_mesher.cpp unit/test_radani.cpp
  unit/test_gltf.cpp unit/test_gltf_conformance.cpp unit/test_gltf_meshopt.cpp unit/test_atomic_file.cpp unit/test_transfer.cpp unit/test_render.cpp unit/test_fuzz_corpus.cpp
  unit/test_deformation.cpp unit/test_baked.cpp unit/test_bvh.cpp unit/test_cpus.cpp unit/test_pocl_tidy.cpp)
target_link_libraries(unit_tests PRIVATE mflm_draco meshoptimizer::meshoptimizer)  # the Draco and meshopt tests encode their own meshes
# one tinygltf only (libdraco's own would take its place: CMakeLists.txt)
add_test(NAME Link.OneTinygltf
         COMMAND sh -c "nm --defined-only $<TARGET_FILE:unit_tests> > unit_tests.symbols && ! grep -q ' T _ZN8tinygltf' unit_tests.symbols")
set_tests_properties(Link.OneTinygltf PROPERTIES LABELS unit)
target_compile_definitions(unit_tests PRIVATE MFLM_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus")
mflm_test(kernel_tests kernel
  kernel/test_triangle.cpp kernel/test_kernels.cpp kernel/test_polygon_hits.cpp kernel/test_given_rays.cpp
  kernel/test_program_cache.cpp)
mflm_test(scene_tests scenes
  scenes/test_analytic.cpp scenes/test_identity.cpp scenes/test_blender.cpp scenes/test_gltfpack.cpp scenes/test_contact.cpp
  scenes/test_render_scene.cpp scenes/test_study.cpp scenes/test_estimators.cpp scenes/test_lights.cpp
  scenes/test_materials.cpp scenes/test_deforming.cpp scenes/test_frame_states.cpp)
mflm_test(stress_tests stress stress/test_stress.cpp)
# The browser-side tools (the Khronos glTF validator, puppeteer-core for headless Chromium), pinned by
# browser/package-lock.json, installed from npm at configure time beside copies of their scripts.
mflm_npm_ci(browser ${CMAKE_CURRENT_SOURCE_DIR}/browser MFLM_BROWSER_NPM)
if(MFLM_BROWSER_NPM)
  foreach(script validate.mjs view_check.mjs)
    configure_file(browser/${script} ${MFLM_BROWSER_NPM}/${script} COPYONLY)
  endforeach()
endif()
mflm_test(cli_tests cli cli/test_cli.cpp cli/test_memory_plan.cpp cli/test_merge.cpp cli/test_outputs.cpp
          slurm/test_slurm.cpp)
target_compile_definitions(cli_tests PRIVATE MFLM_EXE="$<TARGET_FILE:mflm>" MFLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                           MFLM_BROWSER_NPM="${MFLM_BROWSER_NPM}")
add_dependencies(cli_tests mflm)
# the program links no image or movie library: OpenImageIO and FFmpeg are in a module loaded on
# first use (start-up)
add_test(NAME Link.NoImageLibrariesAtStartUp
         COMMAND sh -c "ldd $<TARGET_FILE:mflm> > mflm.libs && ! grep -qE 'OpenImageIO|libavcodec|libswscale' mflm.libs")
set_tests_properties(Link.NoImageLibrariesAtStartUp PROPERTIES LABELS cli)  # (needs the program built)

add_executable(bench_multiframe bench/bench_multiframe.cpp)
target_link_libraries(bench_multiframe PRIVATE mflm_core mflm_flags)
target_compile_definitions(bench_multiframe PRIVATE MFLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(bench_skip bench/bench_skip.cpp support/test_scenes.cpp support/gltf_writer.cpp)
target_link_libraries(bench_skip PRIVATE mflm_core mflm_flags)
target_include_directories(bench_skip PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(bench_skip PRIVATE -Wno-missing-field-initializers)
target_compile_definitions(bench_skip PRIVATE MFLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_executable(bench_transfer bench/bench_transfer.cpp)
target_link_libraries(bench_transfer PRIVATE mflm_core mflm_flags)

# against Embree 3, only where libembree-dev is installed
find_package(embree 3 QUIET)
if(embree_FOUND)
  add_executable(bench_embree bench/bench_embree.cpp)
  target_link_libraries(bench_embree PRIVATE mflm_core mflm_flags embree)
  target_compile_definitions(bench_embree PRIVATE MFLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_executable(bench_first_shot bench/bench_first_shot.cpp)
  target_link_libraries(bench_first_shot PRIVATE mflm_core mflm_flags embree)
  target_compile_definitions(bench_first_shot PRIVATE MFLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
else()
  message(STATUS "libembree-dev not found: bench_embree and bench_first_shot are not built")
endif()

add_executable(make_data support/make_data.cpp support/test_scenes.cpp support/gltf_writer.cpp)
target_link_libraries(make_data PRIVATE mflm_core nlohmann_json::nlohmann_json)
target_include_directories(make_data PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(make_data PRIVATE -Wno-missing-field-initializers)
