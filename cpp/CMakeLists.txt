# The core library: no Python anywhere in it.
add_library(vdwdrop_core STATIC
  vdwdrop/Kernel.cc
  vdwdrop/CellList.cc
  vdwdrop/Drop.cc
  vdwdrop/Parameters.cc
  vdwdrop/Integrator.cc
  vdwdrop/Threads.cc
  vdwdrop/BuildInfo.cc
)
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
