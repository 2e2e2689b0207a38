# The CLI's sources but the MPI pool, shared by the CLI and the tests' fault-injecting copy.
add_library(vsaopt_cli_parts OBJECT main.cpp arm_commands.cpp picture_commands.cpp
                                    progress_line.cpp stop_signals.cpp sweep_commands.cpp
                                    sweep_progress.cpp design_command.cpp)
target_compile_options(vsaopt_cli_parts PRIVATE ${VSAOPT_WARNINGS})
target_link_libraries(vsaopt_cli_parts PRIVATE vsaopt CLI11::CLI11 nlohmann_json::nlohmann_json)

# vsaopt_cli_with(TARGET NAME [DEFINITIONS ...]): the CLI executable from the parts and
# mpi_pool.cpp compiled with DEFINITIONS.
function(vsaopt_cli_with target name)
  add_executable(${target} mpi_pool.cpp $<TARGET_OBJECTS:vsaopt_cli_parts>)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME ${name}
                                             RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
  target_compile_options(${target} PRIVATE ${VSAOPT_WARNINGS})
  target_link_libraries(${target} PRIVATE vsaopt CLI11::CLI11 nlohmann_json::nlohmann_json)
  if(VSAOPT_MPI_FOUND)
    target_link_libraries(${target} PRIVATE MPI::MPI_CXX)
    target_compile_definitions(${target} PRIVATE VSAOPT_WITH_MPI)
  endif()
  target_compile_definitions(${target} PRIVATE ${ARGN})
endfunction()

# `mpirun -n N vsaopt sweep|design` (issue 18): only the CLI links MPI; the library and the
# Python module stay free of it. MPI's C API through CMake's CXX component (the project
# enables no C compiler), without the deprecated C++ bindings.
set(VSAOPT_MPI_FOUND OFF)
if(VSAOPT_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(VSAOPT_MPI_FOUND ON)
  else()
    message(STATUS "vsaopt: MPI not found (libopenmpi-dev): sweeps and designs run on one machine")
  endif()
endif()
set(VSAOPT_MPI_FOUND ${VSAOPT_MPI_FOUND} PARENT_SCOPE)

vsaopt_cli_with(vsaopt_cli vsaopt)
# The tests' copy that obeys VSAOPT_TEST_MPI_EXIT (a worker that exits unannounced): the
# installed vsaopt has no such hook.
if(VSAOPT_BUILD_TESTS AND VSAOPT_MPI_FOUND)
  vsaopt_cli_with(vsaopt_cli_fault_injection vsaopt_fault_injection VSAOPT_FAULT_INJECTION)
endif()
