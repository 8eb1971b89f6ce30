cmake_minimum_required(VERSION 3.22)
# C as well as CXX: PCL's config pulls VTK, whose config needs MPI's C target (DEVELOPERS.md).
project(meshgrasp VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(MESHGRASP_WERROR "Treat warnings in meshgrasp's own code as errors" OFF)
option(MESHGRASP_BUILD_TESTS "Build the test suite" ON)
option(MESHGRASP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# ---- Dependencies: Debian packages only -------------------------------------------------------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs objdetect ml)
find_package(PCL 1.12 REQUIRED COMPONENTS common kdtree search features registration filters
             sample_consensus segmentation)
find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL)
find_package(PkgConfig REQUIRED)
# Debian ships Bullet in float and double builds; link the double one and take its compile flags
# (BT_USE_DOUBLE_PRECISION) from the same .pc file, so headers and library always agree.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)

# Links go through LLVM's lld where the compiler takes it (Debian's `lld`, which setup.sh
# installs): the programs and the dozens of test executables link against PCL, VTK and OpenCV,
# and lld links them several times faster than GNU ld (DEVELOPERS.md).
option(MESHGRASP_USE_LLD "Link with lld when the compiler supports -fuse-ld=lld" ON)
if(MESHGRASP_USE_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX "-fuse-ld=lld" MESHGRASP_HAVE_LLD)
  if(MESHGRASP_HAVE_LLD)
    add_link_options("-fuse-ld=lld")
  endif()
endif()

# Sanitizers (issue 18): e.g. -DMESHGRASP_SANITIZE=address,undefined. Under ASan, Eigen would
# switch to its hand-made aligned allocator (Memory.h checks __SANITIZE_ADDRESS__) while Debian's
# PCL was built without it, so a vector PCL resizes would be freed the wrong way:
# EIGEN_MALLOC_ALREADY_ALIGNED=1 keeps both on malloc.
set(MESHGRASP_SANITIZE "" CACHE STRING "Sanitizers to build with (-fsanitize=...), e.g. address,undefined")
if(MESHGRASP_SANITIZE)
  add_compile_options(-fsanitize=${MESHGRASP_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${MESHGRASP_SANITIZE})
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
# libFuzzer targets (tests/fuzz, clang only): the project's code carries libFuzzer's coverage
# instrumentation, each target links libFuzzer's main.
option(MESHGRASP_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(MESHGRASP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MESHGRASP_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(cmake/MeshgraspHelpers.cmake)

# ---- Modules: perception <- sim <- grasp <- tools ---------------------------------------------
add_subdirectory(perception)
add_subdirectory(sim)
add_subdirectory(grasp)
add_subdirectory(tools)

if(MESHGRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
