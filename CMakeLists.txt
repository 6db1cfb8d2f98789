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
option(RSD_BUILD_PYTHON "Build the Python module (import rsd) when Python's headers and pybind11 are found" ON)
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
# LibTorch's at::parallel_for is an inline `#pragma omp parallel` in its headers
# (ATen/ParallelOpenMP.h), so it runs on several threads only in code compiled with OpenMP: without
# this, rsd's own parallel loops (the training operations, GELU, the training products) ran on one
# thread whatever train.threads said.
find_package(OpenMP REQUIRED COMPONENTS CXX)

# The Python module links every library into one shared object, so they are built position-
# independent (no measurable cost on x86-64). Not with the sanitizers: Python would need their
# runtime preloaded.
set(RSD_PYTHON OFF)
if(RSD_BUILD_PYTHON AND NOT RSD_SANITIZE AND NOT RSD_FUZZ)
  # Debian's interpreter by default (its python3-dev and python3-numpy are what setup-deps.sh
  # installs); -DPython3_EXECUTABLE=… builds for another.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  # pybind11 from .venv (scripts/setup-python.sh) first: Debian's 2.10 predates numpy 2, which the
  # venv's Minari and JAX bring, and reads numpy 2's bool arrays wrong.
  if(EXISTS ${PROJECT_SOURCE_DIR}/.venv/bin/python)
    execute_process(COMMAND ${PROJECT_SOURCE_DIR}/.venv/bin/python -m pybind11 --cmakedir
                    OUTPUT_VARIABLE RSD_VENV_PYBIND11 OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE RSD_VENV_RC)
    if(RSD_VENV_RC EQUAL 0 AND EXISTS "${RSD_VENV_PYBIND11}")
      set(pybind11_DIR ${RSD_VENV_PYBIND11} CACHE PATH "pybind11's CMake config" FORCE)
    endif()
  endif()
  find_package(pybind11 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    set(RSD_PYTHON ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    # Under the install prefix: Debian's interpreters look in lib/python3.X/dist-packages (e.g.
    # /usr/local/lib/python3.11/dist-packages), others in lib/python3.X/site-packages.
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sys; print('dist-packages' if any(p.endswith('dist-packages') for p in sys.path) else 'site-packages')"
                    OUTPUT_VARIABLE RSD_PYTHON_PACKAGES OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(SKBUILD)
      # `pip install .` (scikit-build-core, pyproject.toml): the install prefix is the wheel's root.
      set(RSD_PYTHON_INSTALL_DIR . CACHE STRING "where the rsd package goes, under the prefix")
    else()
      set(RSD_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${RSD_PYTHON_PACKAGES}
          CACHE STRING "where cmake --install puts the rsd package, under the prefix")
    endif()
    message(STATUS "rsd: building the Python module for ${Python3_EXECUTABLE} (${Python3_VERSION}), pybind11 ${pybind11_VERSION}")
  else()
    message(STATUS "rsd: no Python module (needs python3-dev and pybind11-dev)")
  endif()
endif()
if(SKBUILD AND NOT RSD_PYTHON)
  message(FATAL_ERROR "pip install: the Python module cannot be built here (Python ${Python3_VERSION} found: "
                      "${Python3_FOUND}, pybind11 found: ${pybind11_FOUND}); install python3-dev "
                      "(scripts/setup-deps.sh) and build with -DRSD_BUILD_PYTHON=ON")
endif()

# Warnings apply to our targets only (LibTorch's headers are included as SYSTEM below).
add_library(rsd_warnings INTERFACE)
target_compile_options(rsd_warnings INTERFACE -Wall -Wextra)
if(RSD_WERROR)
  target_compile_options(rsd_warnings INTERFACE -Werror)
endif()

# LibTorch's imported target carries its include dirs as non-system; wrap it so its warnings stay quiet.
add_library(rsd_torch INTERFACE)
target_link_libraries(rsd_torch INTERFACE ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX)
target_include_directories(rsd_torch SYSTEM INTERFACE ${TORCH_INCLUDE_DIRS})

# Precompiled LibTorch headers. A file holding only #include <torch/torch.h> took 30 s to compile at
# -O3 (AMD Zen 3, beside a build), each of the ~90 rsd files that include it 25-37 s, so parsing it
# was most of a 28-minute build; with the precompiled header those files take about 12 s. GCC accepts a precompiled header
# only under the same -fPIC / -fPIE setting it was made with, so there is one for libraries and one
# for executables, each made once and reused by every target that includes LibTorch
# (rsd_use_torch_pch). A file compiled under options the header was not made with would have GCC
# read the header as text instead, correct but slower (-Winvalid-pch reported none here). GCC only:
# clang (make fuzz) refuses a precompiled header whose options differ in any way.
option(RSD_PCH "Precompile LibTorch's headers once for all targets (GCC)" ON)
if(RSD_PCH AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(RSD_PCH OFF)
endif()
if(RSD_PCH)
  add_library(rsd_torch_pch_lib OBJECT cmake/torch_pch/empty.cc)
  target_link_libraries(rsd_torch_pch_lib PRIVATE rsd_torch)
  target_precompile_headers(rsd_torch_pch_lib PRIVATE <torch/torch.h>)
  add_executable(rsd_torch_pch_exe cmake/torch_pch/main.cc)
  target_link_libraries(rsd_torch_pch_exe PRIVATE rsd_torch)
  target_precompile_headers(rsd_torch_pch_exe PRIVATE <torch/torch.h>)
endif()
function(rsd_use_torch_pch)
  if(NOT RSD_PCH)
    return()
  endif()
  foreach(target IN LISTS ARGN)
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "EXECUTABLE")
      target_precompile_headers(${target} REUSE_FROM rsd_torch_pch_exe)
    else()
      target_precompile_headers(${target} REUSE_FROM rsd_torch_pch_lib)
    endif()
  endforeach()
endfunction()

# rsd_add_library(NAME SOURCES ... DEPS ...) defines rsd_NAME with alias rsd::NAME.
function(rsd_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(rsd_${name} STATIC ${ARG_SOURCES})
  add_library(rsd::${name} ALIAS rsd_${name})
  target_include_directories(rsd_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(rsd_${name} PUBLIC ${ARG_DEPS} PRIVATE rsd_warnings)
endfunction()

add_subdirectory(src/rsd)
if(RSD_PYTHON)
  add_subdirectory(python)
endif()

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
