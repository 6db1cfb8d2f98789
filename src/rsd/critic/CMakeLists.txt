rsd_add_library(critic
  SOURCES quantile_critic.cc risk_guide.cc fused_critic.cc
  DEPS rsd::nn rsd::risk rsd::diffusion rsd_torch)
