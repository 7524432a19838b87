# Standalone C++ bench; links Debian's HDF5 (the only place C++ writes HDF5).
add_executable(vdwdrop-bench bench_drop.cc)
target_link_libraries(vdwdrop-bench PRIVATE vdwdrop_core)
find_package(HDF5 COMPONENTS C)
if(HDF5_FOUND)
  target_link_libraries(vdwdrop-bench PRIVATE HDF5::HDF5)
  target_compile_definitions(vdwdrop-bench PRIVATE VDWDROP_HAVE_HDF5=1)
endif()
