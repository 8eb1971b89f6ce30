# grasp: the simulated parallel-jaw gripper, grasp choice and grasp trials. Depends on sim and
# perception; Bullet stays inside its .cpp files (through sim/bullet_world_internal.h).
meshgrasp_add_library(meshgrasp_grasp
  SOURCES
    annotate/antipodal_grasps.cpp
    annotate/auto_annotation.cpp
    annotate/mesh_preparation.cpp
    grasp_execution.cpp
    grasp_failure.cpp
    grasp_planner.cpp
    grasp_trial.cpp
    parallel_jaw_gripper.cpp
    re_view.cpp
  PUBLIC_LIBS meshgrasp_sim meshgrasp_pipeline meshgrasp_evaluation
  PRIVATE_LIBS PkgConfig::BULLET)

# bench: the main job as a library (its seeds, its classifier, shards and the trial loop), for
# the command line and for C++ programs.
meshgrasp_add_library(meshgrasp_bench
  SOURCES bench.cpp
  PUBLIC_LIBS meshgrasp_grasp meshgrasp_classification meshgrasp_sim)
