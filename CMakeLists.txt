cmake_minimum_required(VERSION 3.21)
project(rsd VERSION 0.1.0 LANGUAGES C CXX)

# RS-Diffuser toolkit: one library per folder under src/rsd/, one executable `rsd`.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RSD_WERROR "Treat warnings in rsd's own code as errors (CI turns this on)" OFF)
option(RSD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RSD_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(RSD_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer (make test-asan)" OFF)
option(RSD_FUZZ "Build the harnesses in fuzz/ with libFuzzer (needs clang; make fuzz); without it they replay saved inputs" OFF)

if(RSD_FUZZ)
  # Coverage for libFuzzer on all of rsd's code, and the same sanitizers as RSD_SANITIZE.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(RSD_SANITIZE)
  # -fno-sanitize-recover: the first report aborts the test, so a finding can never scroll past.
  # -fno-omit-frame-pointer: readable stacks. LibTorch itself is not instrumented; its allocations
  # are still checked because ASan replaces malloc for the whole process.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Torch REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)

# Warnings apply to our targets only (LibTorch's headers are included as SYSTEM below).
add_library(rsd_warnings INTERFACE)
target_compile_options(rsd_warnings INTERFACE -Wall -Wextra)
if(RSD_WERROR)
  target_compile_options(rsd_warnings INTERFACE -Werror)
endif()

# LibTorch's imported target carries its include dirs as non-system; wrap it so its warnings stay quiet.
add_library(rsd_torch INTERFACE)
target_link_libraries(rsd_torch INTERFACE ${TORCH_LIBRARIES})
target_include_directories(rsd_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})

# rsd_add_library(NAME SOURCES ... DEPS ...) defines rsd_NAME with alias rsd::NAME.
function(rsd_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(rsd_${name} STATIC ${ARG_SOURCES})
  add_library(rsd::${name} ALIAS rsd_${name})
  target_include_directories(rsd_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(rsd_${name} PUBLIC ${ARG_DEPS} PRIVATE rsd_warnings)
endfunction()

add_subdirectory(src/rsd)

if(RSD_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(RSD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# The fuzz harnesses: libFuzzer programs with RSD_FUZZ, else replay tests of their saved inputs.
if(RSD_BUILD_TESTS OR RSD_FUZZ)
  add_subdirectory(fuzz)
endif()
