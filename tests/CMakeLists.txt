# C++ unit tests: plain executables returning non-zero on failure, linked to the core only.
set(VDWDROP_CPP_TESTS test_kernel test_cell_list test_integrator)
foreach(t ${VDWDROP_CPP_TESTS})
  add_executable(${t} cpp/${t}.cc)
  target_link_libraries(${t} PRIVATE vdwdrop_core)
  add_test(NAME ${t} COMMAND $<TARGET_FILE:${t}>)
endforeach()
