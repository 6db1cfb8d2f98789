# Data-parallel training on PyTorch's c10d runtime (TCPStore rendezvous, ProcessGroupGloo).
# LibTorch's headers for Gloo include <gloo/...> (Debian: libgloo-dev); without them the library
# still builds and Join() explains what to install.
rsd_add_library(distributed
  SOURCES process_group.cc gradient_averager.cc local_launcher.cc
  DEPS rsd::core rsd_torch)
find_path(RSD_GLOO_INCLUDE_DIR gloo/algorithm.h)
if(RSD_GLOO_INCLUDE_DIR)
  target_compile_definitions(rsd_distributed PRIVATE RSD_HAVE_GLOO USE_C10D_GLOO)
  message(STATUS "rsd: distributed training with Gloo (${RSD_GLOO_INCLUDE_DIR}/gloo)")
else()
  message(WARNING "rsd: gloo/algorithm.h not found (install libgloo-dev): built without distributed training")
endif()
