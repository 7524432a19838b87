# Standalone C++ bench. Debian's HDF5 C library is linked here only (the run-file writer), never
# into the Python extension, whose h5py wheel carries its own libhdf5.
add_executable(vdwdrop-bench bench_drop.cc)
target_link_libraries(vdwdrop-bench PRIVATE vdwdrop_core)
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(vdwdrop_h5 STATIC ${PROJECT_SOURCE_DIR}/cpp/vdwdrop/H5Writer.cc)
target_link_libraries(vdwdrop_h5 PUBLIC vdwdrop_core HDF5::HDF5)
target_link_libraries(vdwdrop-bench PRIVATE vdwdrop_h5)
# A hash of the state after a short run per force-pass branch, to compare builds bit for bit.
add_executable(vdwdrop-state-hash state_hash.cc)
target_link_libraries(vdwdrop-state-hash PRIVATE vdwdrop_core)
