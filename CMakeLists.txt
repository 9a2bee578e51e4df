cmake_minimum_required(VERSION 3.20)
project(matchboost VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MATCHBOOST_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MATCHBOOST_WERROR "Treat compiler warnings as errors" ON)
option(MATCHBOOST_FUZZ "Build the libFuzzer targets of the file readers (clang; see scripts/fuzz.sh)" OFF)

set(MATCHBOOST_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion)
if(MATCHBOOST_WERROR)
  list(APPEND MATCHBOOST_WARNINGS -Werror)
endif()

if(MATCHBOOST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MATCHBOOST_FUZZ needs clang for libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # Everything instrumented for coverage and checked by the sanitizers; only the fuzz
  # targets link libFuzzer's main (fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Vulkan REQUIRED)
find_package(Threads REQUIRED)
# calib3d: StereoBM / StereoSGBM, video: DIS optical flow (the baselines of `matchboost eval`).
# imgcodecs for the tests only: its GDAL, codecs and friends are 150 MB of libraries a
# bundle cannot carry (scripts/bundle.sh), so the program reads and writes images through
# libpng and libjpeg (host/io/image_file.hpp), and the tests check those against it.
find_package(OpenCV REQUIRED COMPONENTS core imgproc calib3d video imgcodecs)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

include(cmake/EmbedShaders.cmake)

# Every shaders/*.comp becomes SPIR-V at build time and is linked into the library.
file(GLOB_RECURSE MATCHBOOST_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp)
matchboost_embed_shaders(matchboost_shaders
  SOURCES ${MATCHBOOST_SHADERS}
  INCLUDE_DIR ${CMAKE_SOURCE_DIR}/shaders/include)

add_library(matchboost_core STATIC
  host/vk/check.cpp
  host/vk/context.cpp
  host/vk/buffer.cpp
  host/vk/compute_pipeline.cpp
  host/vk/command_stream.cpp
  host/vk/timestamps.cpp
  host/vk/shader_library.cpp
  host/stack/channel_chunks.cpp
  host/stack/integral.cpp
  host/stack/box_sums.cpp
  host/stack/soft_assign.cpp
  host/stack/soft_assign_fast.cpp
  host/stack/bow_cells.cpp
  host/stack/representation_stack.cpp
  host/stack/representation_names.cpp
  host/stumps/cost_volume.cpp
  host/stumps/stumps_fast.cpp
  host/stumps/stumps_fast_stereo.cpp
  host/stumps/stump_groups.cpp
  host/stumps/stumps_device_stereo.cpp
  host/stumps/stereo_border.cpp
  host/stumps/device_bands.cpp
  host/stumps/device_cells.cpp
  host/stumps/classifier.cpp
  host/pipeline/disparity.cpp
  host/pipeline/compute_path.cpp
  host/pipeline/matcher.cpp
  host/pipeline/volume_decisions.cpp
  host/io/json_writer.cpp
  host/pipeline/match_spec.cpp
  host/pipeline/match_pair.cpp
  host/pipeline/pair_outputs.cpp
  host/pipeline/stage_checks.cpp
  host/pipeline/verify.cpp
  host/datasets/synthetic_image.cpp
  kernels_ref/integral.cpp
  kernels_ref/box_sums.cpp
  kernels_ref/soft_assign.cpp
  kernels_ref/bow_cells.cpp
  kernels_ref/stumps.cpp
  kernels_ref/cell_candidates.cpp
  kernels_ref/permutohedral.cpp
  kernels_ref/local_planes.cpp
  kernels_ref/mean_field.cpp
  kernels_ref/census.cpp
  kernels_ref/sgm.cpp
)
# CPU-only stages, one folder per kind of work.
file(GLOB MATCHBOOST_CPU_STAGES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/host/features/*.cpp
  ${CMAKE_SOURCE_DIR}/host/codebook/*.cpp
  ${CMAKE_SOURCE_DIR}/host/io/*.cpp
  ${CMAKE_SOURCE_DIR}/host/model/*.cpp
  ${CMAKE_SOURCE_DIR}/host/datasets/*.cpp
  ${CMAKE_SOURCE_DIR}/host/evaluation/*.cpp
  ${CMAKE_SOURCE_DIR}/host/training/*.cpp
  ${CMAKE_SOURCE_DIR}/host/crf/*.cpp
  ${CMAKE_SOURCE_DIR}/host/batch/*.cpp
  ${CMAKE_SOURCE_DIR}/host/sgm/*.cpp
  ${CMAKE_SOURCE_DIR}/host/flow/*.cpp)
target_sources(matchboost_core PRIVATE ${MATCHBOOST_CPU_STAGES})
target_include_directories(matchboost_core PUBLIC
  ${CMAKE_SOURCE_DIR}
  ${CMAKE_SOURCE_DIR}/shaders/include)
target_link_libraries(matchboost_core PUBLIC Vulkan::Vulkan Threads::Threads Eigen3::Eigen
  opencv_core opencv_imgproc opencv_calib3d opencv_video PRIVATE matchboost_shaders PNG::PNG JPEG::JPEG)
target_include_directories(matchboost_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The reference must evaluate float expressions exactly as written (no fused multiply-add),
# as the shaders do: stump thresholds and soft weights are compared across the two.
target_compile_options(matchboost_core PRIVATE ${MATCHBOOST_WARNINGS} -ffp-contract=off)

add_executable(matchboost
  tools/main.cpp
  tools/cli.cpp
  tools/cmd_devices.cpp
  tools/bench_rows.cpp
  tools/bench_stages.cpp
  tools/bench_crf.cpp
  tools/bench_endtoend.cpp
  tools/bench_sgm.cpp
  tools/shipped_assets.cpp
  tools/cmd_bench.cpp
  tools/cmd_codebooks.cpp
  tools/cmd_match.cpp
  tools/cmd_batch.cpp
  tools/cmd_verify.cpp
  tools/regularisation_options.cpp
  tools/mode_option.cpp
  tools/cmd_random_model.cpp
  tools/cmd_eval.cpp
  tools/score_table.cpp
  tools/stereo_scoring.cpp
  tools/cmd_train.cpp
  tools/cmd_pseudo_labels.cpp
  tools/pseudo_label_options.cpp
  tools/matching.cpp
)
target_link_libraries(matchboost PRIVATE matchboost_core)
# Shipped files the tools read (codebooks, models), found from any working directory.
target_compile_definitions(matchboost PRIVATE MATCHBOOST_ASSET_DIR="${CMAKE_SOURCE_DIR}/assets")
target_compile_options(matchboost PRIVATE ${MATCHBOOST_WARNINGS})

# `cmake --install` makes the relocatable bundle (scripts/bundle.sh): bin/matchboost, lib/
# with every shared library it needs beyond the C and C++ runtime (the Vulkan loader
# included, the driver not: the machine's own), the shipped models and vocabularies.
# DT_RPATH, not DT_RUNPATH: a RUNPATH serves only the program's own dependencies, and the
# libraries' dependencies (liblapack's libgfortran, ...) must come from lib/ as well.
set_target_properties(matchboost PROPERTIES INSTALL_RPATH "$ORIGIN/../lib")
target_link_options(matchboost PRIVATE -Wl,--disable-new-dtags)
install(TARGETS matchboost
  RUNTIME_DEPENDENCIES
    PRE_EXCLUDE_REGEXES "^ld-linux" "^linux-vdso" "^libc\\.so" "^libm\\.so" "^libstdc\\+\\+\\.so" "^libgcc_s\\.so"
                        "^libpthread\\.so" "^libdl\\.so" "^librt\\.so"
  RUNTIME DESTINATION bin
  LIBRARY DESTINATION lib)
install(FILES assets/codebooks-middlebury2006.mbcb assets/stereo-middlebury2006.mbmodel assets/stereo-kitti-selfsupervised.mbmodel
              assets/flow-chairs-sintel-quarter.mbmodel assets/flow-chairs-sintel-middlebury.mbmodel
              assets/change-levir-cdnet.mbmodel assets/change-levir-cdnet-sztaki-oscd.mbmodel
        DESTINATION share/matchboost)
install(PROGRAMS scripts/check.sh DESTINATION .)

if(MATCHBOOST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MATCHBOOST_FUZZ)
  add_subdirectory(fuzz)
endif()
