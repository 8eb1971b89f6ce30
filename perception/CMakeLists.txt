# perception: runs on any RGB-D frame; depends on neither sim nor grasp. PCL and OpenCV stay
# inside its .cpp files; its headers expose only Eigen and the project's own types.
meshgrasp_add_library(meshgrasp_perception
  SOURCES
    camera.cpp
    depth_segmentation.cpp
    detection_overlay.cpp
    detection_pipeline.cpp
    error.cpp
    fpfh_features.cpp
    fpfh_ransac_registration.cpp
    frame_io.cpp
    grasp_region_transfer.cpp
    hog_svm_classifier.cpp
    icp_refinement.cpp
    mesh_io.cpp
    mesh_primitives.cpp
    object_library.cpp
    object_model.cpp
    point_cloud.cpp
    pose_error.cpp
    training_crops.cpp
    triangle_mesh.cpp
  PUBLIC_LIBS Eigen3::Eigen
  PRIVATE_LIBS assimp::assimp nlohmann_json::nlohmann_json opencv_core opencv_imgproc
    opencv_imgcodecs opencv_objdetect opencv_ml ${PCL_LIBRARIES})
target_include_directories(meshgrasp_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(meshgrasp_perception PRIVATE ${PCL_DEFINITIONS})
target_compile_definitions(meshgrasp_perception PUBLIC
  MESHGRASP_DEFAULT_OBJECTS_DIR="${PROJECT_SOURCE_DIR}/scenes/objects")
