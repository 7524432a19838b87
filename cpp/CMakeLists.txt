# The core library: no Python anywhere in it.
add_library(vdwdrop_core STATIC
  vdwdrop/Kernel.cc
  vdwdrop/CellList.cc
  vdwdrop/Drop.cc
  vdwdrop/Parameters.cc
  vdwdrop/Integrator.cc
  vdwdrop/NeighbourLists.cc
  vdwdrop/PairPass.cc
  vdwdrop/DensityTreatment.cc
  vdwdrop/ForcePass.cc
  vdwdrop/CohesiveCorrection.cc
  vdwdrop/TimeStepping.cc
  vdwdrop/Observables.cc
  vdwdrop/Threads.cc
  vdwdrop/BuildInfo.cc
)
# The SIMD-lane row passes (density rows, force rows, cohesive density) gather per-neighbour data (L_j, P_j, u_j, ...) into vectors: GCC 12's
# tuning for recent Intel cores emulates gathers with scalar loads, which the bench measured
# slower there than the gather instructions (bench/README.md). Values are loaded exactly either way.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mtune-ctrl=use_gather_4parts,use_gather" VDWDROP_HAS_TUNE_GATHER)
if(VDWDROP_HAS_TUNE_GATHER)
  set_source_files_properties(vdwdrop/DensityTreatment.cc vdwdrop/ForcePass.cc vdwdrop/Observables.cc PROPERTIES COMPILE_OPTIONS "-mtune-ctrl=use_gather_4parts,use_gather")
endif()
# The pair lanes (PairLanes.h) where the target has AVX-512 or AVX2 with FMA; OFF builds the portable loops,
# which `make test` also builds and tests.
option(VDWDROP_PAIR_LANES "Use the pair lanes where the target has AVX-512 or AVX2 with FMA" ON)
if(NOT VDWDROP_PAIR_LANES)
  target_compile_definitions(vdwdrop_core PUBLIC VDWDROP_PORTABLE_PAIRS)
endif()
# GCC 12 warns that its own AVX-512 intrinsics (rsqrt14, extract; the pair lanes' and Eigen's
# reductions) read an undefined register, a false positive that GCC 13 no longer reports: off for
# the core and everything that links it.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(vdwdrop_core PUBLIC -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
target_include_directories(vdwdrop_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vdwdrop_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
target_compile_definitions(vdwdrop_core PRIVATE
  VDWDROP_VERSION="${PROJECT_VERSION}"
  VDWDROP_COMPILER="${VDWDROP_COMPILER}"
  VDWDROP_FLAGS="${VDWDROP_FLAGS}")

if(VDWDROP_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core
    bindings/module.cc
    bindings/export_Kernel.cc
    bindings/export_Drop.cc
    bindings/export_Integrator.cc
    bindings/export_Neighbours.cc)
  target_link_libraries(_core PRIVATE vdwdrop_core)
  target_compile_definitions(_core PRIVATE VDWDROP_VERSION="${PROJECT_VERSION}")
  install(TARGETS _core DESTINATION vdwdrop)
endif()
