rsd_add_library(diffusion
  SOURCES noise_schedule.cc plan_noising.cc sampler.cc
  DEPS rsd::core rsd::nn rsd_torch)
