# Google Benchmark programs: timings of the hot paths' parts (never pass/fail tests).
find_package(benchmark REQUIRED)
add_executable(rsd_kernels_bench kernels_bench.cc)
target_link_libraries(rsd_kernels_bench PRIVATE rsd::critic rsd::nn benchmark::benchmark rsd_warnings)
rsd_use_torch_pch(rsd_kernels_bench)
