# Environments link MuJoCo, never LibTorch. The MJCF models are embedded into the library
# (mujoco/embed_models.cmake) so an installed binary needs no source tree; they are also installed
# to share/rsd/models for users who want to start their own variant from them.
find_package(mujoco REQUIRED)
include(mujoco/embed_models.cmake)
file(GLOB RSD_MJCF_MODELS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mujoco/models/*.xml)
rsd_embed_models(${CMAKE_CURRENT_BINARY_DIR}/embedded_models.cc ${RSD_MJCF_MODELS})

rsd_add_library(envs
  SOURCES point_mass.cc registry.cc vector_env.cc
          mujoco/mujoco_model.cc mujoco/mujoco_env.cc mujoco/risky_locomotion.cc
          mujoco/ant_obstacle.cc ${CMAKE_CURRENT_BINARY_DIR}/embedded_models.cc
  DEPS rsd::core mujoco::mujoco)
install(FILES ${RSD_MJCF_MODELS} DESTINATION share/rsd/models)
