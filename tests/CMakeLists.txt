# C++ unit tests: plain executables returning non-zero on failure, linked to the core only.
set(VDWDROP_CPP_TESTS test_kernel test_cell_list test_integrator)
foreach(t ${VDWDROP_CPP_TESTS})
  add_executable(${t} cpp/${t}.cc)
  target_link_libraries(${t} PRIVATE vdwdrop_core)
  add_test(NAME ${t} COMMAND $<TARGET_FILE:${t}>)
endforeach()
# GCC 12's false uninitialised warnings on its own AVX-512 intrinsics (cpp/CMakeLists.txt).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set_property(SOURCE cpp/test_kernel.cc APPEND PROPERTY COMPILE_OPTIONS "-Wno-maybe-uninitialized;-Wno-uninitialized")
endif()
