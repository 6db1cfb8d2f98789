# Fast tests run by default (`make test`); tests labelled `slow` run with `make test-slow`.
include(GoogleTest)

# Every test process runs single-threaded unless the test sets its thread count itself: ctest -j N
# runs N tests at once, and train.threads = 0 (the presets' value) would otherwise give each one
# every core — on 2 cores, two test processes of 2 OpenMP threads each waited on each other's
# descheduled threads, 7 min for the fast suite instead of 3.5 (CQL's bandit test 7.6 → 142 s).
set(RSD_TEST_ENV "OMP_NUM_THREADS=1")

function(rsd_add_test_binary name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE rsd_test_support GTest::gtest_main rsd_warnings)
  rsd_use_torch_pch(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} ENVIRONMENT ${RSD_TEST_ENV} DISCOVERY_TIMEOUT 60)
endfunction()

# Environments and core threading: no LibTorch, so this binary builds in seconds.
add_executable(rsd_env_tests envs/mujoco_env_test.cc core/thread_pool_test.cc)
target_link_libraries(rsd_env_tests PRIVATE rsd::envs GTest::gtest_main GTest::gmock rsd_warnings)
target_include_directories(rsd_env_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
gtest_discover_tests(rsd_env_tests PROPERTIES LABELS fast ENVIRONMENT ${RSD_TEST_ENV} DISCOVERY_TIMEOUT 60)

add_library(rsd_test_support INTERFACE)
target_link_libraries(rsd_test_support INTERFACE rsd::core rsd::risk rsd::data)
target_include_directories(rsd_test_support INTERFACE ${PROJECT_SOURCE_DIR}/tests)

rsd_add_test_binary(rsd_foundation_tests fast
  core/config_test.cc core/rng_test.cc core/atomic_file_test.cc core/machine_test.cc
  risk/risk_measure_test.cc risk/return_metrics_test.cc
  data/hdf5_io_test.cc data/minari_io_test.cc data/returns_test.cc data/window_sampler_test.cc
  data/normalizer_test.cc data/relabel_test.cc data/penalty_resampling_test.cc)

target_link_libraries(rsd_test_support INTERFACE rsd::nn rsd::diffusion rsd::critic rsd::agents)

rsd_add_test_binary(rsd_model_tests fast
  model/diffusion_test.cc model/critic_test.cc model/rs_diffuser_test.cc
  model/inverse_dynamics_test.cc model/gelu_test.cc model/fused_dit_test.cc model/preset_test.cc
  model/dit_training_ops_test.cc model/amx_bf16_test.cc model/avx512_bf16_test.cc model/runtime_test.cc model/layer_norm_test.cc)
target_compile_definitions(rsd_model_tests PRIVATE RSD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One ctest entry for the whole binary: its tests share one trained model (SetUpTestSuite), which
# per-test discovery would train once per test.
add_executable(rsd_three_behaviours_test model/three_behaviours_test.cc)
target_link_libraries(rsd_three_behaviours_test PRIVATE rsd_test_support GTest::gtest_main rsd_warnings)
rsd_use_torch_pch(rsd_three_behaviours_test)
add_test(NAME ThreeBehaviours COMMAND rsd_three_behaviours_test)
# COST: start the two longest tests first so they overlap the many short ones.
set_tests_properties(ThreeBehaviours PROPERTIES LABELS fast COST 1000 ENVIRONMENT ${RSD_TEST_ENV})

target_link_libraries(rsd_test_support INTERFACE rsd::envs rsd::eval)

rsd_add_test_binary(rsd_benchmark_tests fast
  envs/point_mass_test.cc eval/metrics_test.cc eval/sac_test.cc eval/rollout_test.cc eval/calibration_test.cc
  eval/scripted_paths_test.cc)

# Tests that run the real `rsd` binary, one ctest entry per binary (their cases share fixtures
# made once in SetUpTestSuite). COST: the long ones start first so they overlap the short ones.
function(rsd_add_binary_test name test_name cost source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE rsd_test_support GTest::gtest_main rsd_warnings)
  target_compile_definitions(${name} PRIVATE RSD_BINARY="$<TARGET_FILE:rsd>" RSD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} rsd)
  rsd_use_torch_pch(${name})
  add_test(NAME ${test_name} COMMAND ${name})
  set_tests_properties(${test_name} PROPERTIES LABELS fast COST ${cost} ENVIRONMENT ${RSD_TEST_ENV})
endfunction()

rsd_add_binary_test(rsd_end_to_end_test EndToEnd 500 eval/end_to_end_test.cc)
# The table of bad inputs (tests/cli/bad_inputs.txt) and SIGKILL during train, collect and eval.
rsd_add_binary_test(rsd_bad_inputs_test BadInputs 200 cli/bad_inputs_test.cc)
rsd_add_binary_test(rsd_kill_resume_test KillAndResume 300 cli/kill_resume_test.cc)
# Data-parallel training (issue #23): ranks on loopback against one process, resume, failures.
rsd_add_binary_test(rsd_distributed_test Distributed 250 cli/distributed_test.cc)
target_link_libraries(rsd_distributed_test PRIVATE rsd::distributed rsd::agents)
# The same for every baseline: two ranks follow one process, and resume bit for bit.
rsd_add_binary_test(rsd_distributed_baselines_test DistributedBaselines 250 cli/distributed_baselines_test.cc)
target_link_libraries(rsd_distributed_baselines_test PRIVATE rsd::baselines)
# train.threads: the same weights on one thread and two for every algorithm; 0 is the process's cores.
rsd_add_binary_test(rsd_train_threads_test TrainThreads 150 cli/train_threads_test.cc)
target_link_libraries(rsd_train_threads_test PRIVATE rsd::agents)

# `rsd collect` writes the same data under other kernel settings (cli/portable_kernels.h).
rsd_add_binary_test(rsd_portable_collect_test PortableCollect 30 cli/portable_collect_test.cc)
target_link_libraries(rsd_portable_collect_test PRIVATE rsd::data)

# The offline baselines and their shared toolkit.
rsd_add_test_binary(rsd_baselines_tests fast baselines/quantile_test.cc baselines/conservative_penalty_test.cc
                    baselines/baselines_test.cc baselines/diffusion_baselines_test.cc)
target_link_libraries(rsd_baselines_tests PRIVATE rsd::baselines)
target_compile_definitions(rsd_baselines_tests PRIVATE RSD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
rsd_add_test_binary(rsd_baselines_slow_tests slow baselines/baselines_slow_test.cc)
target_link_libraries(rsd_baselines_slow_tests PRIVATE rsd::baselines)
# `rsd suite`: the suite file's checks and the real runner on a tiny suite.
rsd_add_binary_test(rsd_suite_test Suite 200 cli/suite_test.cc)
target_link_libraries(rsd_suite_test PRIVATE rsd::suite)

# `long`: the three fast tests that spend most of their time training, on the library code the
# unit tests already run (the statistical three-behaviour model; every baseline across two ranks;
# every algorithm on one and two threads). The sanitizer pass (make test-asan) leaves them out:
# under ASan + UBSan they took 528, 296 and 136 s of its 1,200 s on 2 Zen 3 cores. Every other pass
# runs them, and `make test-asan-all` runs them under the sanitizers too.
set_property(TEST ThreeBehaviours DistributedBaselines TrainThreads APPEND PROPERTY LABELS long)

# `plumbing`: the tests of process plumbing — error messages and exit codes, SIGKILL and resume, the
# suite runner's bookkeeping, ranks on loopback, the Python wrapper of the CLI. What they compare is
# two runs under the same numeric settings, or text; the kernels' own determinism and numbers are
# the unit tests' (Baselines.DeterministicAndResumeIsBitExact, RsDiffuserTraining.Resume*,
# ThreeBehaviours, EndToEnd's batched-against-one-by-one evaluation, TrainThreads). So .ci/run's
# extra passes under other kernel settings (OPENBLAS_CORETYPE, RSD_KERNELS) leave them out: on an
# AVX-512 machine those are three passes, and these six are the suite's longest multi-process tests.
set_property(TEST BadInputs KillAndResume Suite Distributed DistributedBaselines APPEND PROPERTY LABELS plumbing)

# `import rsd` (issue #22): the Python module against the CLI, with .venv's Gymnasium when
# scripts/setup-python.sh made it (the Gymnasium checks skip, saying why, without it).
if(RSD_PYTHON)
  set(RSD_TEST_PYTHON ${Python3_EXECUTABLE})
  if(EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
    set(RSD_TEST_PYTHON ${PROJECT_SOURCE_DIR}/.venv/bin/python)
  endif()
  add_test(NAME PythonModule COMMAND ${RSD_TEST_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_rsd_module.py)
  set_tests_properties(PythonModule PROPERTIES LABELS "fast;plumbing" COST 200
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;RSD_BINARY=$<TARGET_FILE:rsd>;RSD_SOURCE_DIR=${PROJECT_SOURCE_DIR};${RSD_TEST_ENV}")
  # `pip install .` into a fresh environment: a second build of the libraries, so slow.
  add_test(NAME PythonPipInstall COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/test_pip_install.py)
  set_tests_properties(PythonPipInstall PROPERTIES LABELS slow TIMEOUT 3600
    ENVIRONMENT "RSD_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()
