# sim: Bullet scene and EGL RGB-D camera. Depends on perception's core, model and frame rooms (it
# writes the frames perception reads) and on classification for datagen's training crops. Bullet,
# EGL/GL and OpenCV stay inside its .cpp files.
meshgrasp_add_library(meshgrasp_sim
  SOURCES
    dataset/bop_format.cpp
    dataset/dataset_generation.cpp
    physics/collision_geometry_cache.cpp
    physics/collision_samples.cpp
    physics/stable_poses.cpp
    physics/collision_shapes.cpp
    physics/convex_decomposition.cpp
    physics/convex_hull.cpp
    physics/mass_properties.cpp
    physics/physics_world.cpp
    physics/solid_voxels.cpp
    physics/surface_clipping.cpp
    render/camera_presets.cpp
    render/color_camera_model.cpp
    render/depth_sensor_model.cpp
    render/egl_context.cpp
    render/image_blur.cpp
    render/gl_program.cpp
    render/rgbd_renderer_egl.cpp
    scene/scene.cpp
    scene/scene_simulation.cpp
  PUBLIC_LIBS meshgrasp_classification meshgrasp_model meshgrasp_frame
  PRIVATE_LIBS PkgConfig::BULLET OpenGL::EGL OpenGL::OpenGL
    nlohmann_json::nlohmann_json)
