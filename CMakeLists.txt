cmake_minimum_required(VERSION 3.25)
project(vsaopt VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Optimal control of elastic and variable-stiffness robot joints")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(VSAOPT_BUILD_TESTS "Build the tests" ON)
option(VSAOPT_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
option(VSAOPT_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(VSAOPT_PYTHON "Build the Python module vsaopt (needs pybind11 and python3-dev)" ON)
option(VSAOPT_MPI "Let the CLI's sweep and design run over MPI when OpenMPI is found" OFF)

include(GNUInstallDirs)
# The CLI finds libvsaopt.so next to itself when installed.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvodes nvecserial sunmatrixdense sunlinsoldense)
find_package(Boost 1.74 REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(TBB REQUIRED)
find_package(urdfdom REQUIRED)  # URDF chains (issue 16)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)  # Debian ships no CMake config for it

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "MSVC")
  set(VSAOPT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports -Wrestrict inside libstdc++ for plain std::string concatenation at -O2/-O3
  # (GCC bug 105651, fixed in 13); the warning says nothing about this code.
  list(APPEND VSAOPT_WARNINGS -Wno-restrict)
endif()

add_subdirectory(src)
add_subdirectory(apps/vsaopt)

if(VSAOPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VSAOPT_PYTHON)
  add_subdirectory(python)
endif()
if(VSAOPT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(VSAOPT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# --- install and the exported CMake package: find_package(vsaopt) -> vsaopt::vsaopt ---
include(CMakePackageConfigHelpers)
install(TARGETS vsaopt EXPORT vsaoptTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS vsaopt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/vsaopt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY examples/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vsaopt/examples)
install(EXPORT vsaoptTargets NAMESPACE vsaopt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vsaopt)
configure_package_config_file(cmake/vsaoptConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/vsaoptConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vsaopt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vsaoptConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vsaoptConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/vsaoptConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vsaopt)
