# Object generator: the five models of the paper from parameters (writes scenes/objects).
meshgrasp_add_library(meshgrasp_objectgen
  SOURCES
    objectgen/teapot.cpp
    objectgen/objects.cpp
    objectgen/scan_like.cpp
  PUBLIC_LIBS meshgrasp_model)

# The bench's records, its table, its gates and its HTML report: a library of its own so that
# the unit tests reach them without the command line.
meshgrasp_add_library(meshgrasp_bench_report
  SOURCES
    bench_report.cpp
    bench_gates.cpp
    html_report.cpp
    svg_plot.cpp
  PUBLIC_LIBS meshgrasp_bench nlohmann_json::nlohmann_json
  PRIVATE_LIBS opencv_core opencv_imgproc opencv_imgcodecs)

# The command-line tool, built as bin/meshgrasp.
add_executable(meshgrasp meshgrasp_main.cpp commands_objects.cpp commands_render.cpp
  commands_detect.cpp commands_dataset.cpp commands_bench.cpp commands_evaluate.cpp)
target_link_libraries(meshgrasp PRIVATE meshgrasp_objectgen meshgrasp_perception
  meshgrasp_sim meshgrasp_grasp meshgrasp_bench meshgrasp_bench_report CLI11::CLI11
  nlohmann_json::nlohmann_json)
meshgrasp_set_warnings(meshgrasp)
# The subcommands' files share one precompiled header: CLI11 and nlohmann's JSON, header-only,
# are most of each file's compile.
target_precompile_headers(meshgrasp PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <Eigen/Core>
  <Eigen/Geometry> <iostream> <string> <vector>)
