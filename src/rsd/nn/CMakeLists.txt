rsd_add_library(nn
  SOURCES mlp.cc time_embedding.cc dit.cc ema.cc gelu.cc runtime.cc fused_ops.cc packed_linear.cc fused_dit.cc
  DEPS rsd::core rsd_torch ${CMAKE_DL_LIBS})
# The GELU loops vectorise only when GCC may evaluate both sides of their clamps (select instead
# of branch), which IEEE trap semantics forbid; nothing in rsd relies on floating-point traps.
set_source_files_properties(gelu.cc fused_ops.cc PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
