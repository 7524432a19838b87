cmake_minimum_required(VERSION 3.19)

if(DEFINED SKBUILD_PROJECT_NAME)
  project(${SKBUILD_PROJECT_NAME} VERSION ${SKBUILD_PROJECT_VERSION} LANGUAGES CXX)
else()
  project(vdwdrop VERSION 0.1.0 LANGUAGES CXX)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# Wheels built by scikit-build-core get the Python extension only; a plain CMake build gets the
# C++ tests and the bench as well (and the extension if pybind11 is found).
if(SKBUILD)
  set(_vdwdrop_plain OFF)
else()
  set(_vdwdrop_plain ON)
endif()
option(VDWDROP_BUILD_TESTS "Build the C++ tests" ${_vdwdrop_plain})
option(VDWDROP_BUILD_BENCH "Build the vdwdrop-bench executable" ${_vdwdrop_plain})
option(VDWDROP_BUILD_PYTHON "Build the pybind11 extension vdwdrop._core" ${SKBUILD})
# -march=native is safe only where the binary runs on the machine that builds it, as with a local
# `pip install .`; turn it off for binaries that travel.
option(VDWDROP_NATIVE "Compile with -march=native" ON)

find_package(Eigen3 3.3 CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

add_compile_options(-Wall -Wextra -Wconversion -Wno-sign-conversion)
# sqrt without errno lets the pair loops vectorise; nothing in vdwdrop reads errno.
add_compile_options(-fno-math-errno)
if(VDWDROP_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=native" VDWDROP_HAS_MARCH_NATIVE)
  if(VDWDROP_HAS_MARCH_NATIVE)
    add_compile_options(-march=native)
  endif()
endif()
# Report the flags into every build record.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _vdwdrop_bt)
get_directory_property(_vdwdrop_opts COMPILE_OPTIONS)
string(REPLACE ";" " " _vdwdrop_opts "${_vdwdrop_opts}")
set(VDWDROP_COMPILER "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}")
set(VDWDROP_FLAGS "${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_vdwdrop_bt}} ${_vdwdrop_opts} ${OpenMP_CXX_FLAGS}")

add_subdirectory(cpp)

if(VDWDROP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VDWDROP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
