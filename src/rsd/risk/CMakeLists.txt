rsd_add_library(risk
  SOURCES risk_measure.cc return_metrics.cc
  DEPS rsd::core rsd_torch)
