# sim: Bullet scene and EGL RGB-D camera. Depends on perception's core, model and frame rooms (it
# writes the frames perception reads) and on classification for datagen's training crops. Bullet,
# EGL/GL and OpenCV stay inside its .cpp files.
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
  PUBLIC_LIBS meshgrasp_classification meshgrasp_model meshgrasp_frame
  PRIVATE_LIBS PkgConfig::BULLET OpenGL::EGL OpenGL::OpenGL
    nlohmann_json::nlohmann_json)
