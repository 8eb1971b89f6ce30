# sim: Bullet scene and EGL RGB-D camera. Depends on perception (it writes the frames perception
# reads); Bullet, EGL/GL and OpenCV stay inside its .cpp files.
meshgrasp_add_library(meshgrasp_sim
  SOURCES
    bop_format.cpp
    camera_presets.cpp
    collision_shapes.cpp
    dataset_generation.cpp
    depth_sensor_model.cpp
    physics_world.cpp
    rgbd_renderer_egl.cpp
    scene.cpp
    scene_simulation.cpp
  PUBLIC_LIBS meshgrasp_perception
  PRIVATE_LIBS PkgConfig::BULLET OpenGL::EGL OpenGL::OpenGL
    nlohmann_json::nlohmann_json)
