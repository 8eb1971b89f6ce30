# perception: runs on any RGB-D frame; depends on neither sim nor grasp.
meshgrasp_add_library(meshgrasp_perception
  SOURCES
    camera.cpp
    error.cpp
    triangle_mesh.cpp
    mesh_io.cpp
    object_model.cpp
    object_library.cpp
  PUBLIC_LIBS Eigen3::Eigen
  PRIVATE_LIBS assimp::assimp nlohmann_json::nlohmann_json)
target_compile_definitions(meshgrasp_perception PUBLIC
  MESHGRASP_DEFAULT_OBJECTS_DIR="${PROJECT_SOURCE_DIR}/scenes/objects")
