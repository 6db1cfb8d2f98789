rsd_add_library(nn
  SOURCES mlp.cc time_embedding.cc dit.cc ema.cc gelu.cc runtime.cc fused_ops.cc packed_linear.cc fused_dit.cc fast_linear.cc dit_training_ops.cc amx_bf16.cc avx512_bf16.cc row_draws.cc layer_norm.cc
  DEPS rsd::core rsd_torch ${CMAKE_DL_LIBS})
# The GELU and softmax-exponential loops vectorise only when GCC may evaluate both sides of their
# clamps (select instead of branch), which IEEE trap semantics forbid; nothing in rsd relies on
# floating-point traps. The fused path's row reductions (LayerNorm) vectorise where an
# `omp simd reduction` pragma allows their additions to be reordered — those loops only, not the
# whole file: -fassociative-math would fold the exponential's rounding trick (fast_exp.h) away.
set_source_files_properties(gelu.cc PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
set_source_files_properties(fused_ops.cc PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fopenmp-simd")
