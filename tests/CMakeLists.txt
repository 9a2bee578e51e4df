find_package(GTest REQUIRED)
file(GLOB MATCHBOOST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(matchboost_tests ${MATCHBOOST_TEST_SOURCES})
# imgcodecs: OpenCV's own image reader and writer, the oracle matchboost's codecs are
# checked against and a quick way to write fixtures; the program does not link it.
target_link_libraries(matchboost_tests PRIVATE matchboost_core opencv_imgcodecs GTest::gtest_main)
target_compile_options(matchboost_tests PRIVATE ${MATCHBOOST_WARNINGS})
# End-to-end tests run the command-line program itself.
add_dependencies(matchboost_tests matchboost)
target_compile_definitions(matchboost_tests PRIVATE MATCHBOOST_BINARY="$<TARGET_FILE:matchboost>"
  MATCHBOOST_SOURCE_DIR="${CMAKE_SOURCE_DIR}" MATCHBOOST_BUILD_DIR="${CMAKE_BINARY_DIR}"
  MATCHBOOST_VERSION="${PROJECT_VERSION}")
include(GoogleTest)
gtest_discover_tests(matchboost_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The command line: help texts, bad input, and a small real bench run.
function(matchboost_cli_test name exit_status output_regex)
  add_test(NAME cli.${name}
    COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:matchboost>;${ARGN}" -DEXPECT_EXIT=${exit_status}
            "-DEXPECT_OUTPUT=${output_regex}" -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_command.cmake)
endfunction()
matchboost_cli_test(help 0 "commands:.*bench.*devices" --help)
matchboost_cli_test(bench_help 0 "--grid-channels N.*default: 512.*--json" bench --help)
matchboost_cli_test(unknown_command 2 "unknown command 'nonsense'" nonsense)
matchboost_cli_test(unknown_option 2 "unknown option --frobnicate" bench --frobnicate)
matchboost_cli_test(bad_integer 2 "--repeat expects an integer, got 'many'" bench --repeat many)
matchboost_cli_test(missing_image 1 "/nonexistent/left.png: no such file" bench --left /nonexistent/left.png)
matchboost_cli_test(unreadable_image 1 "expect_command.cmake: not a readable image"
  bench --left ${CMAKE_CURRENT_SOURCE_DIR}/expect_command.cmake)
matchboost_cli_test(bad_device 1 "--device no-such-gpu: no Vulkan device name contains it" bench --device no-such-gpu)
matchboost_cli_test(devices 0 "0: .*maxStorageBufferRange" devices)
# The shipped demo pair (Debian's opencv-doc, installed by scripts/install-deps.sh),
# few channels and one repetition: the JSON line, with the device checked against the CPU.
matchboost_cli_test(bench_json 0 "\"checked_against_reference\":true,\"stage\":\"integral\",\"variant\":\"pair grid 3 ch\",\"path\":\"vulkan\""
  bench --json --validation --stages integral --channels 2 --grid-channels 3 --repeat 1)
# Every path end to end on a small crop, each checked against the reference.
matchboost_cli_test(bench_endtoend_json 0 "\"stage\":\"endtoend\",\"variant\":\"4 d x 20 stumps\",\"path\":\"reference\".*\"candidates_per_s\":.*\"stump_evals_per_s\":.*\"path\":\"cpu\".*\"path\":\"vulkan\".*\"wta_ms\""
  bench --json --validation --stages endtoend --cv-crop 48x32 --cv-disparities 4 --cv-stumps 20 --words 8)
matchboost_cli_test(bench_flow_endtoend_json 0 "\"stage\":\"flow_endtoend\",\"variant\":\"1024x436, 500 stumps, scale 0.125, range 2, CRF\",\"path\":\"cpu\".*\"matched_width\":128,\"matched_height\":55,\"candidates\":25.*\"fusion_ms\".*\"crf_ms\".*\"refine_ms\".*\"dis_ms\".*\"dis_fusion_ms\".*\"path\":\"vulkan\""
  bench --json --validation --stages flow_endtoend --flow-scale 0.125 --flow-range 2 --flow-crf --flow-paths cpu,vulkan)
matchboost_cli_test(bench_sgm_json 0 "\"stage\":\"sgm\",\"variant\":\"12 d x 8 paths\",\"path\":\"reference\".*\"path\":\"cpu\".*\"path\":\"vulkan\".*\"kernel_ms\":.*\"bands\":1.*\"path_updates_per_s\":.*\"stage\":\"sgm_chain\".*\"path\":\"opencv_sgbm\""
  bench --json --stages sgm --cv-crop 64x48 --sgm-disparities 12)
matchboost_cli_test(bench_unknown_stage 2 "unknown stage 'warp'" bench --stages integral,warp)
matchboost_cli_test(bench_missing_codebooks 1 "/nonexistent.mbcb" bench --stages features --codebooks /nonexistent.mbcb)
matchboost_cli_test(codebooks_help 0 "--samples-per-image N.*default: 3000" codebooks --help)
matchboost_cli_test(codebooks_missing_images 1 "/nonexistent/train: no such file or folder" codebooks --images /nonexistent/train)
matchboost_cli_test(stereo_help 0 "usage: matchboost stereo LEFT RIGHT.*--max-disparity D.*default: 63" stereo --help)
matchboost_cli_test(stereo_needs_model 2 "--model FILE is required" stereo a.png b.png --out /tmp/x)
matchboost_cli_test(stereo_crf_help 0 "--crf-sigma-loc S.*default: 10.*--crf-iterations N.*default: 5" stereo --help)
matchboost_cli_test(stereo_crf_bad_sigma 2 "--crf-sigma-app must be positive, got -1" stereo a.png b.png --out /tmp/x --crf-sigma-app -1)
matchboost_cli_test(stereo_crf_both 2 "--crf and --no-crf exclude each other" stereo a.png b.png --out /tmp/x --crf --no-crf)
matchboost_cli_test(bench_crf_json 0 "\"stage\":\"crf\",\"variant\":\"8 labels planarity\",\"path\":\"reference\".*\"variant\":\"25 labels flow grid\",\"path\":\"vulkan\""
  bench --json --validation --stages crf --cv-crop 64x48 --crf-labels 8 --crf-iterations 1 --crf-flow-range 2 --crf-flow-crop 32x24)
matchboost_cli_test(batch_help 0 "--manifest FILE.*--shard K/N.*--devices LIST" batch --help)
matchboost_cli_test(batch_needs_manifest 2 "batch: give one of --manifest FILE and --dataset DIR" batch --mode stereo --model m --out o)
matchboost_cli_test(batch_manifest_and_dataset 2 "batch: give one of --manifest FILE and --dataset DIR"
  batch --manifest m --dataset d --mode stereo --model m --out o)
matchboost_cli_test(batch_crf_lrc_needs_crf 2 "--crf-lrc checks the CRF's result: it needs the CRF on" batch --dataset d --mode stereo --model m --out o --no-crf --crf-lrc)
matchboost_cli_test(batch_crf_no_planes_for_change 2 "local planes are for stereo disparities, not change" batch --dataset d --mode change --model m --out o --crf --crf-planarity on)
matchboost_cli_test(batch_bad_scale 2 "batch: --scale must be positive" batch --dataset d --mode stereo --model m --out o --scale 0)
matchboost_cli_test(batch_bad_shard 2 "--shard expects K/N \\(e.g. 0/4\\), got '3'" batch --manifest m --mode stereo --model m --out o --shard 3)
matchboost_cli_test(train_rectangle_help 0 "--rect-offset-cells N.*default: 8.*--rect-size-px N.*default: 24" train --help)
matchboost_cli_test(train_bad_rectangle_size 2 "rectangle offsets must be at least 0 and sizes at least 1"
  train --data d --out m --rect-size-px 0)
matchboost_cli_test(train_bad_cell 2 "train: --cell must be at least 1" train --data d --out m --cell 0)
matchboost_cli_test(verify_one_image 2 "verify: give both LEFT and RIGHT, or neither" verify a.png)
# The device row of the same stage, checked against the reference, validation on.
matchboost_cli_test(bench_crf_vulkan_json 0 "\"stage\":\"crf\",\"variant\":\"8 labels planarity\",\"path\":\"vulkan\".*\"argmax_differ_not_tie\":"
  bench --json --validation --stages crf --cv-crop 64x48 --crf-labels 8 --crf-iterations 1)
