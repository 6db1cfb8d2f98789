add_executable(rsd main.cc data_command.cc train_command.cc plan_command.cc act_command.cc env_command.cc
               collect_command.cc eval_command.cc bench_command.cc suite_command.cc export_command.cc
               portable_kernels.cc)
target_compile_definitions(rsd PRIVATE RSD_VERSION="${PROJECT_VERSION}")
install(TARGETS rsd RUNTIME DESTINATION bin)
target_link_libraries(rsd PRIVATE rsd::core rsd::data rsd::risk rsd::envs rsd::agents rsd::baselines rsd::eval rsd::suite
                      CLI11::CLI11 rsd_warnings)
