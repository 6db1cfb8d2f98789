rsd_add_library(eval
  SOURCES rollout.cc calibration.cc metrics.cc plots.cc paper_tables.cc report.cc
  DEPS rsd::core rsd::risk rsd::envs rsd::agents rsd_torch nlohmann_json::nlohmann_json)
