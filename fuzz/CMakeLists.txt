# libFuzzer targets of the file readers (MATCHBOOST_FUZZ, off by default; scripts/fuzz.sh
# builds and runs them). Everything here is compiled with clang's coverage instrumentation
# and AddressSanitizer + UndefinedBehaviorSanitizer (top-level CMakeLists.txt), so a
# reader's out-of-bounds read or undefined behaviour stops the fuzzer with its input.
#
# The readers' own sources, compiled again here, and nothing else: the fuzzers need no
# device code, and building only these keeps the fuzz build to a minute.
add_library(matchboost_fuzz_readers STATIC
  ${CMAKE_SOURCE_DIR}/host/io/atomic_file.cpp
  ${CMAKE_SOURCE_DIR}/host/io/byte_stream.cpp
  ${CMAKE_SOURCE_DIR}/host/io/pfm.cpp
  ${CMAKE_SOURCE_DIR}/host/io/flo.cpp
  ${CMAKE_SOURCE_DIR}/host/io/npy.cpp
  ${CMAKE_SOURCE_DIR}/host/io/image_file.cpp
  ${CMAKE_SOURCE_DIR}/host/io/png_codec.cpp
  ${CMAKE_SOURCE_DIR}/host/io/jpeg_codec.cpp
  ${CMAKE_SOURCE_DIR}/host/io/pnm_codec.cpp
  ${CMAKE_SOURCE_DIR}/host/codebook/codebook.cpp
  ${CMAKE_SOURCE_DIR}/host/model/model.cpp
  ${CMAKE_SOURCE_DIR}/host/stack/representation_names.cpp
  ${CMAKE_SOURCE_DIR}/host/batch/manifest.cpp)
target_include_directories(matchboost_fuzz_readers PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/shaders/include)
target_include_directories(matchboost_fuzz_readers SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# Headers only (model.hpp reaches the representation stack's declarations).
target_link_libraries(matchboost_fuzz_readers PUBLIC Vulkan::Vulkan Eigen3::Eigen opencv_core opencv_imgproc PNG::PNG JPEG::JPEG)
target_compile_options(matchboost_fuzz_readers PRIVATE ${MATCHBOOST_WARNINGS} -ffp-contract=off)

set(MATCHBOOST_FUZZ_TARGETS codebook_file model_file pfm flo npy manifest image)
add_custom_target(matchboost_fuzzers)
foreach(target ${MATCHBOOST_FUZZ_TARGETS})
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE matchboost_fuzz_readers)
  target_compile_options(fuzz_${target} PRIVATE ${MATCHBOOST_WARNINGS})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(matchboost_fuzzers fuzz_${target})
endforeach()
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE matchboost_fuzz_readers)
target_compile_options(fuzz_make_seeds PRIVATE ${MATCHBOOST_WARNINGS})
add_dependencies(matchboost_fuzzers fuzz_make_seeds)
