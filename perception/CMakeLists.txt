# perception: runs on any RGB-D frame; depends on neither sim nor grasp. One static library per
# room, so that the arrows between rooms are the link lines below (a room links only the rooms it
# includes). PCL and OpenCV stay inside the .cpp files; headers expose only Eigen and the project's
# own types.
#
#   core <- model, frame <- segmentation <- classification
#                 frame, model <- registration, transfer <- pipeline <- evaluation
set(MESHGRASP_OPENCV opencv_core opencv_imgproc opencv_imgcodecs)

# core: errors, random streams, stopwatch, JSON input files, atomic file writes, workers.
meshgrasp_add_library(meshgrasp_core
  SOURCES core/error.cpp core/json_file.cpp core/atomic_file.cpp core/workers.cpp
  PUBLIC_LIBS Eigen3::Eigen nlohmann_json::nlohmann_json)

# model: meshes, mesh files, object models and the library (the paper's Models, Eq. 1).
meshgrasp_add_library(meshgrasp_model
  SOURCES model/triangle_mesh.cpp model/mesh_primitives.cpp model/mesh_io.cpp model/mesh_file_check.cpp
    model/object_model.cpp model/object_library.cpp
  PUBLIC_LIBS meshgrasp_core
  PRIVATE_LIBS assimp::assimp nlohmann_json::nlohmann_json)
target_compile_definitions(meshgrasp_model PUBLIC
  MESHGRASP_DEFAULT_OBJECTS_DIR="${PROJECT_SOURCE_DIR}/scenes/objects")

# frame: camera intrinsics and RGB-D frames on disk.
meshgrasp_add_library(meshgrasp_frame
  SOURCES frame/camera.cpp frame/frame_io.cpp frame/pixel_rect.cpp frame/bop_dataset.cpp
  PUBLIC_LIBS meshgrasp_core
  PRIVATE_LIBS nlohmann_json::nlohmann_json ${MESHGRASP_OPENCV})

# segmentation: Algorithm 1 with the support-plane extension.
meshgrasp_add_library(meshgrasp_segmentation
  SOURCES segmentation/depth_segmentation.cpp segmentation/support_plane.cpp
    segmentation/colour_holes.cpp
  PUBLIC_LIBS meshgrasp_frame
  PRIVATE_LIBS ${MESHGRASP_OPENCV})

# classification: Classifier_obj (HOG + linear SVM): segment crops, feature rows, linear SVMs, the
# model file, and the training crops (crops.json and the crops datagen writes).
meshgrasp_add_library(meshgrasp_classification
  SOURCES classification/segment_crop.cpp classification/classifier_features.cpp
    classification/linear_svm.cpp classification/classifier_model_file.cpp
    classification/hog_svm_classifier.cpp classification/crop_selection.cpp
    classification/crops_file.cpp classification/training_crops.cpp
  PUBLIC_LIBS meshgrasp_segmentation meshgrasp_model
  PRIVATE_LIBS nlohmann_json::nlohmann_json ${MESHGRASP_OPENCV} opencv_objdetect opencv_ml)

# registration: clouds, FPFH, Algorithm 2 and the ICP baselines, one concept per file pair.
# pcl_conversion_internal.h and kd_tree_pcl_internal.h hold PCL types and are included only by these .cpp files.
meshgrasp_add_library(meshgrasp_registration
  SOURCES registration/point_cloud.cpp registration/pcl_conversion.cpp registration/kd_tree.cpp
    registration/alignment_score.cpp registration/rigid_transform.cpp registration/pcl_console.cpp
    registration/icp_refinement.cpp registration/fpfh_features.cpp
    registration/feature_matching.cpp registration/registration.cpp
    registration/ransac_hypothesis.cpp registration/paper_ransac.cpp
    registration/prerejective_registration.cpp registration/fast_problem.cpp
    registration/fast_judge.cpp registration/fast_sampler.cpp registration/fast_starts.cpp
    registration/fast_refiner.cpp registration/fast_registration.cpp
    registration/fpfh_ransac_registration.cpp
    registration/surface_polish.cpp
  PUBLIC_LIBS meshgrasp_frame meshgrasp_model
  PRIVATE_LIBS ${PCL_LIBRARIES})
target_include_directories(meshgrasp_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(meshgrasp_registration PRIVATE ${PCL_DEFINITIONS})

# transfer: grasp regions into the scene (Eq. 3), Jaccard (Eq. 4), pose errors.
meshgrasp_add_library(meshgrasp_transfer
  SOURCES transfer/grasp_region_transfer.cpp transfer/pose_error.cpp
  PUBLIC_LIBS meshgrasp_frame meshgrasp_model)

# pipeline: the stages on one frame, and a picture of what they found.
meshgrasp_add_library(meshgrasp_pipeline
  SOURCES pipeline/detection_pipeline.cpp pipeline/detection_overlay.cpp pipeline/pose_check.cpp
  PUBLIC_LIBS meshgrasp_segmentation meshgrasp_registration meshgrasp_transfer
  PRIVATE_LIBS ${MESHGRASP_OPENCV})

# evaluation: how a detection is scored against its truth (the bench's rules), and the pipeline
# scored on a BOP-format dataset.
meshgrasp_add_library(meshgrasp_evaluation
  SOURCES evaluation/detection_scoring.cpp evaluation/dataset_evaluation.cpp
  PUBLIC_LIBS meshgrasp_pipeline
  PRIVATE_LIBS nlohmann_json::nlohmann_json)

# Everything above, for the tools and tests that use the whole of perception.
add_library(meshgrasp_perception INTERFACE)
target_link_libraries(meshgrasp_perception INTERFACE meshgrasp_pipeline meshgrasp_classification
  meshgrasp_evaluation)
