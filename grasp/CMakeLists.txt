# grasp: the simulated parallel-jaw gripper and grasp trials. Depends on sim and perception.
add_library(meshgrasp_grasp INTERFACE)
target_link_libraries(meshgrasp_grasp INTERFACE meshgrasp_sim meshgrasp_perception)
