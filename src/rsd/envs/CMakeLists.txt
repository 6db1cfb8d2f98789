# Environments link MuJoCo (later), never LibTorch.
rsd_add_library(envs
  SOURCES point_mass.cc registry.cc vector_env.cc
  DEPS rsd::core)
