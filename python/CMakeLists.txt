# The Python package `vsaopt` (issue 17): the compiled module vsaopt/_vsaopt (pybind11) beside
# vsaopt/__init__.py, in the build tree at python/vsaopt/ (PYTHONPATH=<build>/python) and
# installed under lib/python3/dist-packages/vsaopt, finding libvsaopt.so by a relative RPATH.

# Debian's pybind11 and numpy are for Debian's interpreter; a python3 earlier on PATH (pyenv,
# a venv) would not have them.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
if(Python_FOUND)
  find_package(pybind11 2.10 CONFIG)
endif()
if(NOT Python_FOUND OR NOT pybind11_FOUND)
  message(STATUS "vsaopt: no Python bindings (needs python3-dev and pybind11-dev)")
  set(VSAOPT_PYTHON OFF CACHE BOOL "" FORCE)
  return()
endif()

set(VSAOPT_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/vsaopt)
set(VSAOPT_PYTHON_INSTALL_DIR lib/python3/dist-packages/vsaopt
    CACHE STRING "Where `cmake --install` puts the Python package, relative to the prefix")

pybind11_add_module(vsaopt_python MODULE NO_EXTRAS bindings.cpp)  # no LTO: a quicker build
target_compile_options(vsaopt_python PRIVATE ${VSAOPT_WARNINGS})
target_link_libraries(vsaopt_python PRIVATE vsaopt)
file(RELATIVE_PATH libdir_from_package ${CMAKE_INSTALL_PREFIX}/${VSAOPT_PYTHON_INSTALL_DIR}
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set_target_properties(vsaopt_python PROPERTIES
  OUTPUT_NAME _vsaopt
  LIBRARY_OUTPUT_DIRECTORY ${VSAOPT_PYTHON_PACKAGE_DIR}
  INSTALL_RPATH "$ORIGIN/${libdir_from_package}")
# The pure-Python part, copied beside the module (again whenever it changes).
add_custom_command(
  OUTPUT ${VSAOPT_PYTHON_PACKAGE_DIR}/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/vsaopt/__init__.py
          ${VSAOPT_PYTHON_PACKAGE_DIR}/__init__.py
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vsaopt/__init__.py)
add_custom_target(vsaopt_python_files ALL DEPENDS ${VSAOPT_PYTHON_PACKAGE_DIR}/__init__.py)
add_dependencies(vsaopt_python vsaopt_python_files)

install(TARGETS vsaopt_python LIBRARY DESTINATION ${VSAOPT_PYTHON_INSTALL_DIR})
install(FILES vsaopt/__init__.py DESTINATION ${VSAOPT_PYTHON_INSTALL_DIR})

if(VSAOPT_BUILD_TESTS)
  # The tests compare with the CLI and read examples/ and the bad-input corpus.
  set(python_test_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
      "VSAOPT_CLI=$<TARGET_FILE:vsaopt_cli>" "VSAOPT_SOURCE=${PROJECT_SOURCE_DIR}"
      "MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/matplotlib" "PYTHONDONTWRITEBYTECODE=1")
  set(sanitized OFF)
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=address")
    # An ASan-built extension loads only into an interpreter started with the ASan runtime
    # (and UBSan's) preloaded; CPython's own allocations are not ours to leak-check (the C++
    # suite leak-checks the library).
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE asan OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                    OUTPUT_VARIABLE ubsan OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND python_test_env "LD_PRELOAD=${asan} ${ubsan}" "ASAN_OPTIONS=detect_leaks=0")
    set(sanitized ON)
  endif()
  # Under a sanitizer the seconds-long solves (`heavy`) would take ~8 min (measured 505 s for
  # the whole file set); the rest covers every binding path at ASan's speed.
  set(selection "")
  if(sanitized)
    set(selection -m "not heavy")
  endif()
  add_test(NAME python_bindings
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${selection}
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_bindings PROPERTIES ENVIRONMENT "${python_test_env}" TIMEOUT 1200)
  if(NOT sanitized)
    # Wall-clock claims (the GIL released, Ctrl-C, no leak): alone on the machine, and not
    # under a sanitizer, whose quarantine grows the process and whose slowdown is uneven.
    add_test(NAME python_bindings_timing
             COMMAND ${Python_EXECUTABLE} -m pytest -q -s -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests_timing)
    set_tests_properties(python_bindings_timing PROPERTIES
                         ENVIRONMENT "${python_test_env}" TIMEOUT 900 RUN_SERIAL TRUE)
  endif()
  add_test(NAME python_install_and_import
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_work -DPYTHON=${Python_EXECUTABLE}
      -DPACKAGE_DIR=${VSAOPT_PYTHON_INSTALL_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_install_test.cmake)
  set_tests_properties(python_install_and_import PROPERTIES
                       ENVIRONMENT "${python_test_env}" TIMEOUT 300)
endif()
