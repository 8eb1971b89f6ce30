# Tests mirror the source tree: tests/<module>/<stage>_test.cpp for <module>/<stage>.cpp.

# The precompiled header every test reuses (meshgrasp_add_test): built once, with the tests' own
# flags and definitions, so that each test's compile skips GoogleTest, Eigen and nlohmann's JSON.
add_library(meshgrasp_test_pch OBJECT support/pch.cpp)
target_link_libraries(meshgrasp_test_pch PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json
  GTest::gtest)
target_include_directories(meshgrasp_test_pch PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(meshgrasp_test_pch PRIVATE MESHGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
meshgrasp_set_warnings(meshgrasp_test_pch)
target_precompile_headers(meshgrasp_test_pch PRIVATE <gtest/gtest.h> <Eigen/Core>
  <Eigen/Geometry> <nlohmann/json.hpp> <string> <vector>)

meshgrasp_add_test(json_file_test SOURCES perception/core/json_file_test.cpp
  LIBS meshgrasp_core)
meshgrasp_add_test(atomic_file_test SOURCES perception/core/atomic_file_test.cpp
  LIBS meshgrasp_core)
meshgrasp_add_test(triangle_mesh_test SOURCES perception/model/triangle_mesh_test.cpp
  LIBS meshgrasp_perception)
meshgrasp_add_test(mesh_io_test SOURCES perception/model/mesh_io_test.cpp
  LIBS meshgrasp_perception)
meshgrasp_add_test(object_model_test SOURCES perception/model/object_model_test.cpp
  LIBS meshgrasp_perception nlohmann_json::nlohmann_json)
meshgrasp_add_test(pose_error_test SOURCES perception/transfer/pose_error_test.cpp
  LIBS meshgrasp_perception)
meshgrasp_add_test(grasp_region_transfer_test SOURCES perception/transfer/grasp_region_transfer_test.cpp
  LIBS meshgrasp_perception)
meshgrasp_add_test(bop_dataset_test SOURCES perception/frame/bop_dataset_test.cpp
  LIBS meshgrasp_frame)
meshgrasp_add_test(detection_scoring_test SOURCES perception/evaluation/detection_scoring_test.cpp
  LIBS meshgrasp_evaluation)
meshgrasp_add_test(depth_segmentation_test SOURCES perception/segmentation/depth_segmentation_test.cpp
  LIBS meshgrasp_perception)
meshgrasp_add_test(depth_segmentation_scene_test
  SOURCES perception/segmentation/depth_segmentation_scene_test.cpp LIBS meshgrasp_perception)
meshgrasp_add_test(support_plane_test SOURCES perception/segmentation/support_plane_test.cpp
  LIBS meshgrasp_perception)
meshgrasp_add_test(colour_holes_test SOURCES perception/segmentation/colour_holes_test.cpp
  LIBS meshgrasp_segmentation)
# registration: one test per file pair of perception/registration/.
meshgrasp_add_test(point_cloud_test SOURCES perception/registration/point_cloud_test.cpp
  LIBS meshgrasp_registration)
meshgrasp_add_test(kd_tree_test SOURCES perception/registration/kd_tree_test.cpp
  LIBS meshgrasp_registration)
meshgrasp_add_test(alignment_score_test SOURCES perception/registration/alignment_score_test.cpp
  LIBS meshgrasp_registration)
meshgrasp_add_test(rigid_transform_test SOURCES perception/registration/rigid_transform_test.cpp
  LIBS meshgrasp_registration)
meshgrasp_add_test(icp_refinement_test SOURCES perception/registration/icp_refinement_test.cpp
  LIBS meshgrasp_registration)
meshgrasp_add_test(fpfh_features_test SOURCES perception/registration/fpfh_features_test.cpp
  LIBS meshgrasp_registration)
meshgrasp_add_test(registration_test SOURCES perception/registration/registration_test.cpp
  LIBS meshgrasp_registration)
meshgrasp_add_test(paper_ransac_test SOURCES perception/registration/paper_ransac_test.cpp
  LIBS meshgrasp_registration meshgrasp_transfer COST 5)
meshgrasp_add_test(prerejective_registration_test SOURCES perception/registration/prerejective_registration_test.cpp
  LIBS meshgrasp_registration meshgrasp_transfer)
meshgrasp_add_test(fast_judge_test SOURCES perception/registration/fast_judge_test.cpp
  LIBS meshgrasp_registration meshgrasp_transfer)
meshgrasp_add_test(fast_sampler_test SOURCES perception/registration/fast_sampler_test.cpp
  LIBS meshgrasp_registration meshgrasp_transfer)
meshgrasp_add_test(fast_starts_test SOURCES perception/registration/fast_starts_test.cpp
  LIBS meshgrasp_registration meshgrasp_transfer)
meshgrasp_add_test(surface_polish_test SOURCES perception/registration/surface_polish_test.cpp
  LIBS meshgrasp_registration)
meshgrasp_add_test(segment_crop_test SOURCES perception/classification/segment_crop_test.cpp
  LIBS meshgrasp_classification)
meshgrasp_add_test(classifier_features_test
  SOURCES perception/classification/classifier_features_test.cpp LIBS meshgrasp_classification)
meshgrasp_add_test(linear_svm_test SOURCES perception/classification/linear_svm_test.cpp
  LIBS meshgrasp_classification)
# Writes a format 2 file with OpenCV's own SVM objects, so it links OpenCV's ml module.
meshgrasp_add_test(classifier_model_file_test
  SOURCES perception/classification/classifier_model_file_test.cpp
  LIBS meshgrasp_classification opencv_core opencv_ml)
meshgrasp_add_test(crop_selection_test SOURCES perception/classification/crop_selection_test.cpp
  LIBS meshgrasp_classification)
meshgrasp_add_test(crops_file_test SOURCES perception/classification/crops_file_test.cpp
  LIBS meshgrasp_classification)
meshgrasp_add_test(fast_registration_test SOURCES perception/registration/fast_registration_test.cpp
  LIBS meshgrasp_registration meshgrasp_transfer COST 7)
meshgrasp_add_test(fpfh_ransac_registration_test SOURCES perception/registration/fpfh_ransac_registration_test.cpp
  LIBS meshgrasp_registration meshgrasp_transfer)
meshgrasp_add_test(hog_svm_classifier_test SOURCES perception/classification/hog_svm_classifier_test.cpp
  LIBS meshgrasp_perception)

meshgrasp_add_test(teapot_test SOURCES tools/teapot_test.cpp LIBS meshgrasp_objectgen)
meshgrasp_add_test(objects_test SOURCES tools/objects_test.cpp LIBS meshgrasp_objectgen)
meshgrasp_add_test(cli_objects_test SOURCES tools/cli_objects_test.cpp
  LIBS meshgrasp_perception nlohmann_json::nlohmann_json LABELS cli)
target_compile_definitions(cli_objects_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_objects_test meshgrasp)

meshgrasp_add_test(cli_annotate_test SOURCES tools/cli_annotate_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS cli)
target_compile_definitions(cli_annotate_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_annotate_test meshgrasp)

# The headless Chromium driver of the HTML report's browser tests (Debian's chromium; skips
# without it unless MESHGRASP_REQUIRE_CHROMIUM=1). OpenCV decodes the screenshots.
meshgrasp_add_test(headless_chromium_test SOURCES tools/headless_chromium_test.cpp
  LIBS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs LABELS "cli;browser" TIMEOUT 120)

# Every third-party library of the stack compiles, links and does one real thing.
meshgrasp_add_test(dependency_stack_test SOURCES dependency_stack_test.cpp
  LIBS PkgConfig::BULLET ${PCL_LIBRARIES} opencv_core opencv_imgcodecs OpenGL::EGL
       assimp::assimp
  NO_PCH)
target_include_directories(dependency_stack_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# sim
meshgrasp_add_test(depth_sensor_model_test SOURCES sim/render/depth_sensor_model_test.cpp
  LIBS meshgrasp_sim)
meshgrasp_add_test(camera_presets_test SOURCES sim/render/camera_presets_test.cpp LIBS meshgrasp_sim)
meshgrasp_add_test(scene_test SOURCES sim/scene/scene_test.cpp LIBS meshgrasp_sim)
meshgrasp_add_test(color_camera_model_test SOURCES sim/render/color_camera_model_test.cpp
  LIBS meshgrasp_sim)
meshgrasp_add_test(rgbd_renderer_test SOURCES sim/render/rgbd_renderer_test.cpp LIBS meshgrasp_sim)
meshgrasp_add_test(egl_context_test SOURCES sim/render/egl_context_test.cpp LIBS meshgrasp_sim)
if(MESHGRASP_SANITIZE)
  # Mesa's driver is dlclose()d at eglTerminate: LeakSanitizer then reports its allocations from
  # an "<unknown module>" that no suppression can name. Leak checks stay on everywhere else.
  set_tests_properties(rgbd_renderer_test egl_context_test PROPERTIES
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endif()
meshgrasp_add_test(collision_shapes_test SOURCES sim/physics/collision_shapes_test.cpp
  LIBS meshgrasp_sim meshgrasp_objectgen COST 9)
meshgrasp_add_test(stable_poses_test SOURCES sim/physics/stable_poses_test.cpp LIBS meshgrasp_sim)
meshgrasp_add_test(physics_world_test SOURCES sim/physics/physics_world_test.cpp
  LIBS meshgrasp_sim meshgrasp_objectgen COST 6)
meshgrasp_add_test(dataset_generation_test SOURCES sim/dataset/dataset_generation_test.cpp
  LIBS meshgrasp_sim nlohmann_json::nlohmann_json COST 17)
meshgrasp_add_test(training_crops_test SOURCES perception/classification/training_crops_test.cpp
  LIBS meshgrasp_sim meshgrasp_perception TIMEOUT 900 COST 20)
meshgrasp_add_test(scene_simulation_test SOURCES sim/scene/scene_simulation_test.cpp
  LIBS meshgrasp_sim COST 7)
meshgrasp_add_test(pose_check_test SOURCES perception/pipeline/pose_check_test.cpp
  LIBS meshgrasp_perception)
meshgrasp_add_test(detection_pipeline_test SOURCES perception/pipeline/detection_pipeline_test.cpp
  LIBS meshgrasp_perception meshgrasp_sim TIMEOUT 900 COST 60)
meshgrasp_add_test(cli_render_test SOURCES tools/cli_render_test.cpp
  LIBS meshgrasp_perception nlohmann_json::nlohmann_json LABELS cli)
target_compile_definitions(cli_render_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_render_test meshgrasp)

meshgrasp_add_test(cli_detect_test SOURCES tools/cli_detect_test.cpp
  LIBS meshgrasp_perception nlohmann_json::nlohmann_json LABELS cli)
target_compile_definitions(cli_detect_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_detect_test meshgrasp)

meshgrasp_add_test(cli_classifier_test SOURCES tools/cli_classifier_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS cli TIMEOUT 900 COST 10)
target_compile_definitions(cli_classifier_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_classifier_test meshgrasp)

# `meshgrasp evaluate` on a small datagen dataset, with a classifier `meshgrasp train` makes.
meshgrasp_add_test(cli_evaluate_test SOURCES tools/cli_evaluate_test.cpp
  LIBS meshgrasp_perception nlohmann_json::nlohmann_json LABELS cli TIMEOUT 600 COST 30)
target_compile_definitions(cli_evaluate_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_evaluate_test meshgrasp)

meshgrasp_add_test(cli_real_frames_test SOURCES tools/cli_real_frames_test.cpp
  LIBS meshgrasp_perception nlohmann_json::nlohmann_json LABELS cli TIMEOUT 600 COST 40)
target_compile_definitions(cli_real_frames_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>"
  MESHGRASP_REAL_FRAMES="${PROJECT_SOURCE_DIR}/tests/data/real-rgbd")
add_dependencies(cli_real_frames_test meshgrasp)

# Benchmarks (figures to report, never timed tests): build only.
if(MESHGRASP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  meshgrasp_add_benchmark(rgbd_renderer_benchmark SOURCES sim/render/rgbd_renderer_benchmark.cpp
    LIBS meshgrasp_sim opencv_core opencv_imgproc opencv_imgcodecs)
  meshgrasp_add_benchmark(registration_benchmark SOURCES perception/registration/registration_benchmark.cpp
    LIBS meshgrasp_perception meshgrasp_sim)
  meshgrasp_add_benchmark(physics_world_benchmark SOURCES sim/physics/physics_world_benchmark.cpp
    LIBS meshgrasp_sim)
  # MuJoCo's renderer on the same scene, where Debian's libmujoco-dev is installed (./setup.sh
  # test installs it, so that the harness keeps compiling).
  find_package(mujoco QUIET)
  if(mujoco_FOUND)
    meshgrasp_add_benchmark(mujoco_render_benchmark SOURCES sim/render/mujoco_render_benchmark.cpp
      LIBS meshgrasp_model mujoco::mujoco OpenGL::EGL OpenGL::OpenGL opencv_core opencv_imgproc
        opencv_imgcodecs)
  endif()
endif()

# grasp
meshgrasp_add_test(grasp_execution_test SOURCES grasp/grasp_execution_test.cpp
  LIBS meshgrasp_grasp LABELS grasp TIMEOUT 600)
meshgrasp_add_test(auto_annotation_test SOURCES grasp/auto_annotation_test.cpp
  LIBS meshgrasp_grasp meshgrasp_objectgen COST 12)
meshgrasp_add_test(grasp_planner_test SOURCES grasp/grasp_planner_test.cpp
  LIBS meshgrasp_grasp LABELS grasp)
meshgrasp_add_test(parallel_jaw_gripper_test SOURCES grasp/parallel_jaw_gripper_test.cpp
  LIBS meshgrasp_grasp LABELS grasp)
meshgrasp_add_test(re_view_test SOURCES grasp/re_view_test.cpp LIBS meshgrasp_grasp)
meshgrasp_add_test(grasp_trial_test SOURCES grasp/grasp_trial_test.cpp
  LIBS meshgrasp_bench LABELS grasp)
meshgrasp_add_test(bench_test SOURCES grasp/bench_test.cpp LIBS meshgrasp_bench LABELS grasp)

# The bench's gates (--fail-under, --junit) and HTML report on records made in the test.
meshgrasp_add_test(bench_gates_report_test SOURCES tools/bench_gates_report_test.cpp
  LIBS meshgrasp_bench_report opencv_core opencv_imgcodecs)

# The main job end to end, with the grasp-success gates: `ctest -L grasp`.
meshgrasp_add_test(cli_bench_test SOURCES tools/cli_bench_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS cli grasp TIMEOUT 600 COST 180)
target_compile_definitions(cli_bench_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_bench_test meshgrasp)
# The HTML report of a small bench in headless Chromium (Debian's chromium; `./setup.sh test`
# installs it and requires the test to run).
meshgrasp_add_test(cli_report_browser_test SOURCES tools/cli_report_browser_test.cpp
  LIBS nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs opencv_imgproc
  LABELS "cli;browser" TIMEOUT 300 COST 25)
target_compile_definitions(cli_report_browser_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>"
  MESHGRASP_BUILD_DIR="${CMAKE_BINARY_DIR}")
add_dependencies(cli_report_browser_test meshgrasp)
meshgrasp_add_test(cli_bench_resume_test SOURCES tools/cli_bench_resume_test.cpp
  LIBS meshgrasp_core nlohmann_json::nlohmann_json LABELS cli TIMEOUT 600 COST 40)
target_compile_definitions(cli_bench_resume_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_bench_resume_test meshgrasp)
# tools/slurm/submit_bench.sh on a single-node Slurm cluster the test starts and stops on
# localhost (slurm-wlm and munge: `./setup.sh test` installs them and requires the test to run).
meshgrasp_add_test(cli_slurm_test SOURCES tools/cli_slurm_test.cpp
  LIBS nlohmann_json::nlohmann_json LABELS "cli;slurm" TIMEOUT 600 COST 30)
target_compile_definitions(cli_slurm_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_slurm_test meshgrasp)

# Every C++ file is formatted as .clang-format says (Debian's clang-format, installed by setup.sh).
find_program(MESHGRASP_CLANG_FORMAT NAMES clang-format clang-format-14 REQUIRED)
add_test(NAME format_test COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -DCLANG_FORMAT=${MESHGRASP_CLANG_FORMAT} -P ${PROJECT_SOURCE_DIR}/cmake/CheckFormat.cmake)
set_tests_properties(format_test PROPERTIES LABELS "unit;format" TIMEOUT 120)

# Each room includes only the rooms its arrows allow, and public headers no third-party library
# but Eigen (the table in DEVELOPERS.md).
add_test(NAME layering_test COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
  -P ${PROJECT_SOURCE_DIR}/cmake/CheckLayering.cmake)
set_tests_properties(layering_test PROPERTIES LABELS "unit;layering" TIMEOUT 60)

# `cmake --build BUILD --target sanitize_tests`: the tests labelled sanitize, and no more.
get_property(meshgrasp_sanitize_tests GLOBAL PROPERTY MESHGRASP_SANITIZE_TESTS)
add_custom_target(sanitize_tests DEPENDS ${meshgrasp_sanitize_tests})

if(MESHGRASP_FUZZ)
  add_subdirectory(fuzz)
endif()
