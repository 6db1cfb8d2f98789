rsd_add_library(nn
  SOURCES mlp.cc time_embedding.cc dit.cc ema.cc
  DEPS rsd::core rsd_torch)
