rsd_add_library(agents
  SOURCES checkpoint_layout.cc rank_agreement.cc rs_diffuser/options.cc rs_diffuser/rs_diffuser.cc rs_diffuser/model_file.cc
          rs_diffuser/trainer.cc run_dir.cc behavior/sac.cc behavior/collector.cc behavior/quality_datasets.cc behavior/scripted_paths.cc
  DEPS rsd::core rsd::data rsd::envs rsd::risk rsd::nn rsd::diffusion rsd::critic rsd::dynamics rsd::distributed rsd_torch
       nlohmann_json::nlohmann_json)
target_compile_definitions(rsd_agents PRIVATE RSD_VERSION_STRING="${PROJECT_VERSION}"
                           RSD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/behavior/ DESTINATION share/rsd/behavior OPTIONAL)

# The offline baselines (CQL, CODAC, …) over one shared toolkit (offline/): transition sampler,
# networks, quantile losses, the training loop with checkpoints and resume.
rsd_add_library(baselines
  SOURCES offline/transition_sampler.cc offline/quantile.cc offline/networks.cc offline/conservative_penalty.cc offline/behavior_vae.cc offline/gaussian_risk.cc offline/offline_trainer.cc
          offline/action_diffusion.cc offline/perturbation_actor.cc offline/option_checks.cc offline/data_parallel.cc
          baselines/registry.cc baselines/cql/cql.cc baselines/codac/codac.cc baselines/oraac/oraac.cc baselines/owcpg/owcpg.cc
          baselines/diffusion_ql/diffusion_ql.cc baselines/udac/udac.cc trained_agent.cc
  DEPS rsd::agents rsd::core rsd::data rsd::risk rsd::nn rsd::distributed rsd_torch nlohmann_json::nlohmann_json)
