rsd_add_library(dynamics
  SOURCES inverse_dynamics.cc
  DEPS rsd::nn rsd_torch)
