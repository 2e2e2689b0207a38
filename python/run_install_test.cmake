# Installs the built tree into a scratch prefix and imports the installed package with nothing
# but PYTHONPATH set: the module must find libvsaopt.so through its relative RPATH, not through
# the build tree.
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix}
                OUTPUT_QUIET RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()
set(package ${prefix}/${PACKAGE_DIR})
if(NOT EXISTS ${package}/__init__.py)
  message(FATAL_ERROR "the Python package was not installed at ${package}")
endif()
get_filename_component(site ${package} DIRECTORY)
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env --unset=LD_LIBRARY_PATH PYTHONPATH=${site}
          ${PYTHON} -c "import vsaopt, pathlib, sys
assert pathlib.Path(vsaopt.__file__).parent == pathlib.Path('${package}'), vsaopt.__file__
s = vsaopt.solve(vsaopt.Problem.from_file('${SOURCE_DIR}/examples/case_a.yaml'))
assert s.status == 'optimal' and abs(s.objective - 7.843853958732) < 1e-9, s
print('installed', vsaopt.__version__, 'at', vsaopt.__file__)"
  WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "importing the installed package failed: ${rc}")
endif()
