rsd_add_library(suite
  SOURCES suite_spec.cc suite_lock.cc suite_runner.cc suite_report.cc suite_export.cc
  DEPS rsd::core rsd::risk rsd::agents rsd::baselines rsd::eval nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
