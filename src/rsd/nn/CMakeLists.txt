rsd_add_library(nn
  SOURCES mlp.cc time_embedding.cc dit.cc ema.cc runtime.cc
  DEPS rsd::core rsd_torch ${CMAKE_DL_LIBS})
