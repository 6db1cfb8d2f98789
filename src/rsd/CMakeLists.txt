# Layers, each depending only on those above it in this list.
add_subdirectory(core)
add_subdirectory(risk)
add_subdirectory(data)
add_subdirectory(envs)
add_subdirectory(nn)
add_subdirectory(distributed)
add_subdirectory(diffusion)
add_subdirectory(critic)
add_subdirectory(dynamics)
add_subdirectory(agents)
add_subdirectory(eval)
add_subdirectory(suite)
add_subdirectory(cli)

# Every target here but core and envs includes LibTorch: they share its precompiled header.
rsd_use_torch_pch(rsd_risk rsd_data rsd_nn rsd_distributed rsd_diffusion rsd_critic rsd_dynamics
                  rsd_agents rsd_baselines rsd_eval rsd_suite rsd)
