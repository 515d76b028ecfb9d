# mflm — radiosity animations with the Multi-Frame Lighting Method on OpenCL.
cmake_minimum_required(VERSION 3.20)
project(mflm VERSION 0.3.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(OpenCL REQUIRED)
find_package(glm REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(TinyGLTF REQUIRED)
# KHR_draco_mesh_compression. Debian's libdraco (shared and static) carries a tinygltf of its own,
# of another layout: linked as it is, its definitions take the place of libtinygltf's and the
# heap is corrupted. We link a copy of the archive without its glTF and file objects (the
# decoder and encoder need none of them); a test checks that no second tinygltf is linked.
find_package(draco REQUIRED)
find_library(MFLM_DRACO_ARCHIVE_SOURCE NAMES libdraco.a REQUIRED)
set(MFLM_DRACO_ARCHIVE ${CMAKE_BINARY_DIR}/libmflm_draco.a)
add_custom_command(OUTPUT ${MFLM_DRACO_ARCHIVE}
  COMMAND ${CMAKE_COMMAND} -E copy ${MFLM_DRACO_ARCHIVE_SOURCE} ${MFLM_DRACO_ARCHIVE}
  COMMAND ${CMAKE_AR} d ${MFLM_DRACO_ARCHIVE} tiny_gltf_utils.cc.o gltf_decoder.cc.o
          gltf_encoder.cc.o mesh_io.cc.o scene_io.cc.o
  DEPENDS ${MFLM_DRACO_ARCHIVE_SOURCE}
  COMMENT "libdraco without its own tinygltf")
add_custom_target(mflm_draco_archive DEPENDS ${MFLM_DRACO_ARCHIVE})
add_library(mflm_draco STATIC IMPORTED)
set_target_properties(mflm_draco PROPERTIES IMPORTED_LOCATION ${MFLM_DRACO_ARCHIVE}
                      INTERFACE_INCLUDE_DIRECTORIES /usr/include)
add_dependencies(mflm_draco mflm_draco_archive)
find_package(meshoptimizer REQUIRED)  # EXT_meshopt_compression
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
# The movie encoder (render --format mp4): FFmpeg's libraries, in the image module only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)

# Sanitizers for every target (scripts/test.sh runs the unit tests under address,undefined), and
# the libFuzzer harnesses (clang only; scripts/fuzz.sh).
set(MFLM_SANITIZE "" CACHE STRING "sanitizers for every target, e.g. address,undefined")
option(MFLM_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang)" OFF)
if(MFLM_SANITIZE)
  add_compile_options(-fsanitize=${MFLM_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${MFLM_SANITIZE})
endif()
if(MFLM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MFLM_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Warnings and the arithmetic contract with the kernels (no FMA contraction: the C++ reference
# must match the OpenCL kernels bit for bit).
add_library(mflm_flags INTERFACE)
target_compile_options(mflm_flags INTERFACE -Wall -Wextra -ffp-contract=off)

# Kernels embedded at build time, shared headers inlined.
# (the line kernels are one program, intersect_lines.cl, made of the three files it includes)
set(MFLM_KERNELS global_lines.cl intersect_lines.cl)
set(MFLM_KERNEL_DEPS kernels/shared/mflm_shared.h kernels/shared/polygon_grid.h kernels/shared/all_hits.clh
                     kernels/shared/bundle_grid.clh kernels/shared/frame_hits.clh kernels/intersect_static.cl kernels/intersect_dynamic.cl
                     kernels/intersect_bundles.cl)
foreach(k IN LISTS MFLM_KERNELS)
  list(APPEND MFLM_KERNEL_DEPS kernels/${k})
endforeach()
set(MFLM_KERNEL_CPP ${CMAKE_BINARY_DIR}/generated/kernel_sources.cpp)
string(REPLACE ";" "," MFLM_KERNEL_LIST "${MFLM_KERNELS}")
add_custom_command(
  OUTPUT ${MFLM_KERNEL_CPP}
  COMMAND ${CMAKE_COMMAND} -DKERNEL_DIR=${CMAKE_SOURCE_DIR}/kernels -DOUTPUT=${MFLM_KERNEL_CPP}
          -DKERNELS=${MFLM_KERNEL_LIST} -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${MFLM_KERNEL_DEPS} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels" VERBATIM)

# The view page's files embedded at build time: the page (host/view/page) and three.js, pinned by
# host/view/package-lock.json and installed from npm at configure time.
include(cmake/npm_install.cmake)
mflm_npm_ci(three ${CMAKE_SOURCE_DIR}/host/view MFLM_THREE_NPM)
set(MFLM_VIEW_FILES index.html=${CMAKE_SOURCE_DIR}/host/view/page/index.html
                    viewer.js=${CMAKE_SOURCE_DIR}/host/view/page/viewer.js)
set(MFLM_VIEW_MISSING "")
if(MFLM_THREE_NPM)
  set(three ${MFLM_THREE_NPM}/node_modules/three)
  list(APPEND MFLM_VIEW_FILES three/three.module.min.js=${three}/build/three.module.min.js
       three/addons/loaders/GLTFLoader.js=${three}/examples/jsm/loaders/GLTFLoader.js
       three/addons/utils/BufferGeometryUtils.js=${three}/examples/jsm/utils/BufferGeometryUtils.js
       three/addons/controls/OrbitControls.js=${three}/examples/jsm/controls/OrbitControls.js
       three/LICENSE=${three}/LICENSE)
else()
  set(MFLM_VIEW_MISSING "three.js did not install from npm when this mflm was built (see cmake's warning)")
endif()
set(MFLM_VIEW_DEPS)
foreach(pair IN LISTS MFLM_VIEW_FILES)
  string(REGEX REPLACE "^[^=]*=" "" path "${pair}")
  list(APPEND MFLM_VIEW_DEPS ${path})
endforeach()
string(REPLACE ";" "," MFLM_VIEW_LIST "${MFLM_VIEW_FILES}")
set(MFLM_VIEW_CPP ${CMAKE_BINARY_DIR}/generated/view_assets.cpp)
add_custom_command(
  OUTPUT ${MFLM_VIEW_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${MFLM_VIEW_CPP} -DFILES=${MFLM_VIEW_LIST} -DMISSING=${MFLM_VIEW_MISSING}
          -DFUNCTION=view_assets -DHEADER=pipeline/view_assets.h -P ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${MFLM_VIEW_DEPS} ${CMAKE_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the view page and three.js" VERBATIM)

add_library(mflm_core STATIC
  ${MFLM_KERNEL_CPP}
  ${MFLM_VIEW_CPP}
  host/cl/cl_context.cpp
  host/cl/program_cache.cpp
  host/cl/pocl_tidy.cpp
  host/cl/kernel_args.cpp
  host/scene/gltf_scene.cpp
  host/scene/gltf_materials.cpp
  host/scene/gltf_meshes.cpp
  host/scene/gltf_animations.cpp
  host/scene/animation.cpp
  host/scene/deformation.cpp
  host/scene/draco_primitive.cpp
  host/scene/gltf_prepass.cpp
  host/scene/meshopt_views.cpp
  meshing/patch_mesher.cpp
  meshing/triangle_grid.cpp
  host/accel/bvh.cpp
  host/engine/patch_scene.cpp
  host/engine/patch_size.cpp
  host/engine/polygon_triangles.cpp
  host/engine/frame_states.cpp
  host/engine/solve_parts.cpp
  host/engine/deforming_mesh.cpp
  host/engine/frame_box.cpp
  host/engine/contact_refine.cpp
  host/engine/line_batch.cpp
  host/engine/sphere_lines.cpp
  host/engine/bundle_lines.cpp
  host/engine/line_params.cpp
  host/engine/device_scene.cpp
  host/engine/visibility_list.cpp
  host/engine/multipath_transfer.cpp
  host/engine/multipath_chain_end.cpp
  host/engine/multipath_deposits.cpp
  host/engine/first_shot.cpp
  host/engine/light_sources.cpp
  host/engine/patch_rays.cpp
  host/engine/solver.cpp
  host/engine/line_plan.cpp
  host/engine/memory_plan.cpp
  host/engine/batch_pipeline.cpp
  host/engine/chain_sums.cpp
  host/io/binary_file.cpp
  host/io/radani.cpp
  host/io/radani_write.cpp
  host/animation/radiosity_animation.cpp
  host/io/checkpoint.cpp
  host/io/stats_json.cpp
  host/pipeline/merge_job.cpp
  host/pipeline/submit_job.cpp
  host/pipeline/solve_job.cpp
  host/pipeline/render_job.cpp
  host/pipeline/export_job.cpp
  host/pipeline/view_job.cpp
  host/render/baked_scene.cpp
  host/io/glb_writer.cpp
  host/io/baked_gltf.cpp
  host/render/camera.cpp
  host/render/vertex_radiosity.cpp
  host/render/rasterizer.cpp
  host/render/tone_map.cpp
  host/io/image_io.cpp
  host/io/image_module.cpp
  host/io/movie_file.cpp
  host/study/study.cpp
  host/study/reference.cpp
  host/study/figures.cpp
  host/study/error_measures.cpp
  host/study/plot.cpp
  host/util/progress.cpp
  host/util/parse.cpp
  host/util/bytes.cpp
  host/util/interrupt.cpp
  host/util/memory.cpp
  host/util/cpus.cpp
  host/util/cgroups.cpp
  host/util/atomic_file.cpp)
target_include_directories(mflm_core PUBLIC host ${CMAKE_SOURCE_DIR} kernels)
target_compile_definitions(mflm_core PUBLIC CL_TARGET_OPENCL_VERSION=120 _USE_MATH_DEFINES)
target_link_libraries(mflm_core
  PUBLIC OpenCL::OpenCL glm::glm OpenMeshCore nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE TinyGLTF::TinyGLTF mflm_draco meshoptimizer::meshoptimizer ${CMAKE_DL_LIBS} mflm_flags)
target_compile_options(mflm_core PRIVATE -O3 -Wdouble-promotion)
target_compile_definitions(mflm_core PRIVATE MFLM_BUILD_DIR="${CMAKE_BINARY_DIR}")

# The image module: OpenImageIO and everything it links (hundreds of libraries, half a second
# of start-up) loaded only by the commands that read or write images (io/image_module.h).
add_library(mflm_images MODULE host/images/image_module_oiio.cpp host/images/plot_drawing.cpp
            host/images/movie_encoder_ffmpeg.cpp)
target_include_directories(mflm_images PRIVATE host ${CMAKE_SOURCE_DIR} kernels)
target_link_libraries(mflm_images PRIVATE OpenImageIO::OpenImageIO PkgConfig::FFMPEG glm::glm mflm_flags)
set_target_properties(mflm_images PROPERTIES PREFIX "lib" OUTPUT_NAME mflm_images
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR} CXX_VISIBILITY_PRESET hidden)
add_dependencies(mflm_core mflm_images)

add_executable(mflm host/cli/main.cpp host/cli/commands.cpp host/cli/share_commands.cpp host/cli/options.cpp)
target_link_libraries(mflm PRIVATE mflm_core CLI11::CLI11 mflm_flags)
target_compile_options(mflm PRIVATE -Wdouble-promotion)
target_compile_definitions(mflm PRIVATE MFLM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

option(MFLM_TESTS "Build the tests and benchmarks" ON)
if(MFLM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MFLM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# OpenMesh's property containers trip GCC 12's -Wmaybe-uninitialized once inlined (its headers,
# not our code)
set_source_files_properties(meshing/patch_mesher.cpp PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
