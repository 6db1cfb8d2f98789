rsd_add_library(data
  SOURCES offline_dataset.cc hdf5_file.cc d4rl_io.cc minari_io.cc returns.cc normalizer.cc
          window_sampler.cc dataset_summary.cc relabel.cc penalty_resampling.cc
  DEPS rsd::core rsd::risk rsd::envs rsd_torch ${HDF5_C_LIBRARIES} nlohmann_json::nlohmann_json)
target_include_directories(rsd_data SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
