# sim: Bullet scene and EGL RGB-D camera. Depends on perception (it writes the frames perception
# reads). No sources yet: the scene and camera come with the scene-and-camera issue.
add_library(meshgrasp_sim INTERFACE)
target_link_libraries(meshgrasp_sim INTERFACE meshgrasp_perception)
