# cmake -DPROGRAM=<path> -P check_one_hdf5.cmake: fails unless `ldd PROGRAM` lists at most one
# HDF5 library (libhdf5*.so, the high-level libhdf5_hl excepted: it belongs to one of them).
execute_process(COMMAND ldd ${PROGRAM} OUTPUT_VARIABLE listing RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "ldd ${PROGRAM} failed (${status})")
endif()
string(REGEX MATCHALL "libhdf5[^ \t\n]*\\.so[^ \t\n]*" libraries "${listing}")
list(FILTER libraries EXCLUDE REGEX "_hl")
list(REMOVE_DUPLICATES libraries)
list(LENGTH libraries count)
message(STATUS "HDF5 libraries of ${PROGRAM}: ${libraries}")
if(count GREATER 1)
  message(FATAL_ERROR "${PROGRAM} loads ${count} HDF5 libraries (${libraries}): it must link "
                      "only deal.II's, never fsi_snapshots (serial HDF5)")
endif()
