# Warnings for meshgrasp's own code only; third-party headers come in as SYSTEM includes.
function(meshgrasp_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(MESHGRASP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# meshgrasp_add_library(NAME SOURCES ... [PUBLIC_LIBS ...] [PRIVATE_LIBS ...])
function(meshgrasp_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LIBS;PRIVATE_LIBS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LIBS} PRIVATE ${ARG_PRIVATE_LIBS})
  meshgrasp_set_warnings(${name})
endfunction()

# meshgrasp_add_test(NAME SOURCES ... LIBS ... [LABELS ...] [TIMEOUT seconds] [COST seconds] [NO_PCH])
# One GoogleTest executable per test file pair, registered with CTest under its labels.
function(meshgrasp_add_test name)
  cmake_parse_arguments(ARG "NO_PCH" "TIMEOUT;COST" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    MESHGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  meshgrasp_set_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # Every test compiles against one precompiled header (GoogleTest, Eigen, nlohmann's JSON):
  # those headers are most of a test file's compile time, and there are dozens of test files.
  if(TARGET meshgrasp_test_pch AND NOT ARG_NO_PCH)
    target_precompile_headers(${name} REUSE_FROM meshgrasp_test_pch)
  endif()
  add_test(NAME ${name} COMMAND ${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(labels unit ${ARG_LABELS})
  # The sanitizer subset: every test that needs neither the command-line tool nor more than a
  # few seconds (no COST, which the tests of 5 s and more in Release carry; not cli or grasp):
  # each room's own unit tests, under ASan and UBSan in about a minute (`ctest -L sanitize` in a
  # MESHGRASP_SANITIZE build). The heavy ones run 5-20x slower there.
  if(NOT ARG_COST AND NOT "cli" IN_LIST ARG_LABELS AND NOT "grasp" IN_LIST ARG_LABELS)
    list(APPEND labels sanitize)
    set_property(GLOBAL APPEND PROPERTY MESHGRASP_SANITIZE_TESTS ${name})
  endif()
  set_tests_properties(${name} PROPERTIES LABELS "${labels}" TIMEOUT ${ARG_TIMEOUT})
  # COST: the test's rough seconds, so that `ctest -j` starts the long ones first on a build
  # that has no timings of its own yet (a clean clone in CI); later runs use the measured ones.
  if(ARG_COST)
    set_tests_properties(${name} PROPERTIES COST ${ARG_COST})
  endif()
endfunction()

# meshgrasp_add_benchmark(NAME SOURCES ... LIBS ...): a Google Benchmark program in bench/,
# built but never run by CTest (figures to report, not timed tests).
function(meshgrasp_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark_main)
  meshgrasp_set_warnings(${name})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()
