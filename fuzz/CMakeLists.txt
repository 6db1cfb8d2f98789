# libFuzzer harnesses for every reader of outside input (issue #17 part 3).
#
# With RSD_FUZZ (clang; `make fuzz` runs scripts/fuzz.sh): each harness links libFuzzer, and all of
# rsd's code is compiled with coverage plus ASan + UBSan (flags set in the root CMakeLists).
# Without it (the normal build): each harness links replay_main.cc instead, and the fast suite
# replays every kept input (corpus seeds and the inputs that once found something) through it.
set(RSD_FUZZ_HARNESSES fuzz_risk_spec fuzz_config fuzz_csv fuzz_dataset fuzz_relabel fuzz_model_file)
set(fuzz_risk_spec_DEPS rsd::risk)
set(fuzz_config_DEPS rsd::core)
set(fuzz_csv_DEPS rsd::core)
set(fuzz_dataset_DEPS rsd::data)
set(fuzz_relabel_DEPS rsd::data)
set(fuzz_model_file_DEPS rsd::agents)

# FuzzedDataProvider.h ships with clang; the gcc build reaches it through a folder holding only a
# link to it (clang's other headers must not shadow gcc's).
find_file(RSD_FUZZED_DATA_PROVIDER fuzzer/FuzzedDataProvider.h
          PATHS /usr/lib/llvm-19/lib/clang /usr/lib/llvm-16/lib/clang /usr/lib/llvm-15/lib/clang /usr/lib/llvm-14/lib/clang
          PATH_SUFFIXES 19/include 16/include 15/include 14.0.6/include 14/include NO_DEFAULT_PATH)
if(NOT RSD_FUZZED_DATA_PROVIDER)
  message(STATUS "fuzz: no FuzzedDataProvider.h (install clang); harnesses and their replay tests are skipped")
  return()
endif()
set(provider_dir ${CMAKE_CURRENT_BINARY_DIR}/provider)
file(MAKE_DIRECTORY ${provider_dir}/fuzzer)
file(CREATE_LINK ${RSD_FUZZED_DATA_PROVIDER} ${provider_dir}/fuzzer/FuzzedDataProvider.h SYMBOLIC)

foreach(name IN LISTS RSD_FUZZ_HARNESSES)
  if(RSD_FUZZ)
    add_executable(${name} ${name}.cc)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${name} ${name}.cc replay_main.cc)
    add_test(NAME FuzzReplay.${name}
             COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    set_tests_properties(FuzzReplay.${name} PROPERTIES LABELS fast
                         ENVIRONMENT "RSD_FUZZ_CHECKPOINT=${CMAKE_CURRENT_SOURCE_DIR}/corpus/checkpoint")
  endif()
  target_link_libraries(${name} PRIVATE ${${name}_DEPS} rsd_warnings)
  target_include_directories(${name} SYSTEM PRIVATE ${provider_dir})
endforeach()
# The model-file harness reads checkpoints through LibTorch: it shares the precompiled header.
rsd_use_torch_pch(fuzz_model_file)
