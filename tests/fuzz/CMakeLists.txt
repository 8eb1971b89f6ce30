# libFuzzer targets (MESHGRASP_FUZZ, clang): each loader of files a user hands meshgrasp, on any
# bytes. run_fuzzers.sh builds their seed corpora from the repository's own files and runs each
# for a bounded time; a crash it finds becomes a regression file beside the loader's tests.
function(meshgrasp_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE MESHGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  meshgrasp_set_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set_property(GLOBAL APPEND PROPERTY MESHGRASP_FUZZERS ${name})
endfunction()

meshgrasp_add_fuzzer(fuzz_mesh_import SOURCES fuzz_mesh_import.cpp LIBS meshgrasp_model)
meshgrasp_add_fuzzer(fuzz_object_annotation SOURCES fuzz_object_annotation.cpp
  LIBS meshgrasp_model)
meshgrasp_add_fuzzer(fuzz_camera_json SOURCES fuzz_camera_json.cpp
  LIBS meshgrasp_frame meshgrasp_sim)
meshgrasp_add_fuzzer(fuzz_frame_images SOURCES fuzz_frame_images.cpp LIBS meshgrasp_frame)
meshgrasp_add_fuzzer(fuzz_classifier_file SOURCES fuzz_classifier_file.cpp
  LIBS meshgrasp_classification)
meshgrasp_add_fuzzer(fuzz_bop_scene SOURCES fuzz_bop_scene.cpp LIBS meshgrasp_frame)
meshgrasp_add_fuzzer(fuzz_trials_jsonl SOURCES fuzz_trials_jsonl.cpp
  LIBS meshgrasp_bench_report)

get_property(meshgrasp_fuzzers GLOBAL PROPERTY MESHGRASP_FUZZERS)
add_custom_target(fuzzers DEPENDS ${meshgrasp_fuzzers})
