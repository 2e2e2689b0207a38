add_executable(vsaopt_cli main.cpp arm_commands.cpp picture_commands.cpp progress_line.cpp
                          stop_signals.cpp sweep_commands.cpp sweep_progress.cpp
                          design_command.cpp mpi_pool.cpp)
set_target_properties(vsaopt_cli PROPERTIES OUTPUT_NAME vsaopt
                                            RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(vsaopt_cli PRIVATE ${VSAOPT_WARNINGS})
target_link_libraries(vsaopt_cli PRIVATE vsaopt CLI11::CLI11 nlohmann_json::nlohmann_json)

# `mpirun -n N vsaopt sweep|design` (issue 18): only the CLI links MPI; the library and the
# Python module stay free of it. MPI's C API through CMake's CXX component (the project
# enables no C compiler), without the deprecated C++ bindings.
set(VSAOPT_MPI_FOUND OFF PARENT_SCOPE)
if(VSAOPT_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    target_link_libraries(vsaopt_cli PRIVATE MPI::MPI_CXX)
    target_compile_definitions(vsaopt_cli PRIVATE VSAOPT_WITH_MPI)
    set(VSAOPT_MPI_FOUND ON PARENT_SCOPE)
  else()
    message(STATUS "vsaopt: MPI not found (libopenmpi-dev): sweeps and designs run on one machine")
  endif()
endif()
# The test build's fault injection (VSAOPT_TEST_MPI_EXIT, mpi_pool.cpp): a build without tests
# has no such hook.
if(VSAOPT_BUILD_TESTS)
  target_compile_definitions(vsaopt_cli PRIVATE VSAOPT_FAULT_INJECTION)
endif()
