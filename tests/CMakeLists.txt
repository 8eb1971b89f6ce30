# Tests mirror the source tree: tests/<module>/<stage>_test.cpp for <module>/<stage>.cpp.

meshgrasp_add_test(triangle_mesh_test SOURCES perception/triangle_mesh_test.cpp
  LIBS meshgrasp_perception)
meshgrasp_add_test(mesh_io_test SOURCES perception/mesh_io_test.cpp
  LIBS meshgrasp_perception)
meshgrasp_add_test(object_model_test SOURCES perception/object_model_test.cpp
  LIBS meshgrasp_perception nlohmann_json::nlohmann_json)

meshgrasp_add_test(teapot_test SOURCES tools/teapot_test.cpp LIBS meshgrasp_objectgen)
meshgrasp_add_test(objects_test SOURCES tools/objects_test.cpp LIBS meshgrasp_objectgen)
meshgrasp_add_test(cli_objects_test SOURCES tools/cli_objects_test.cpp
  LIBS meshgrasp_perception nlohmann_json::nlohmann_json LABELS cli)
target_compile_definitions(cli_objects_test PRIVATE MESHGRASP_BINARY="$<TARGET_FILE:meshgrasp>")
add_dependencies(cli_objects_test meshgrasp)

# Every third-party library of the stack compiles, links and does one real thing.
meshgrasp_add_test(dependency_stack_test SOURCES dependency_stack_test.cpp
  LIBS PkgConfig::BULLET ${PCL_LIBRARIES} opencv_core opencv_imgcodecs OpenGL::EGL
       assimp::assimp)
target_include_directories(dependency_stack_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
