find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
find_package(orocos_kdl REQUIRED)  # the independent oracle of the chain dynamics
include(GoogleTest)

# vsaopt_test(NAME [TIMEOUT SECONDS] [ENVIRONMENT VAR=VALUE ...])
function(vsaopt_test name)
  cmake_parse_arguments(arg "" "TIMEOUT" "ENVIRONMENT" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${VSAOPT_WARNINGS})
  target_link_libraries(${name} PRIVATE vsaopt GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    VSAOPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VSAOPT_CLI="$<TARGET_FILE:vsaopt_cli>")
  # ASan runs ~20x slower: tests with long seeded sets run fewer cases there.
  if(CMAKE_CXX_FLAGS MATCHES "sanitize=address")
    target_compile_definitions(${name} PRIVATE VSAOPT_SANITIZER_BUILD)
  endif()
  set(properties)
  if(arg_ENVIRONMENT)
    list(APPEND properties ENVIRONMENT "${arg_ENVIRONMENT}")
  endif()
  if(arg_TIMEOUT)
    list(APPEND properties TIMEOUT ${arg_TIMEOUT})
  endif()
  if(properties)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${properties})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

vsaopt_test(test_joint_model)
vsaopt_test(test_user_models)
vsaopt_test(test_hitting)
vsaopt_test(test_state_bounds)
vsaopt_test(test_simulation)
vsaopt_test(test_energy_balance)
vsaopt_test(test_units)
vsaopt_test(test_problem_loader)
vsaopt_test(test_resonant_law)
vsaopt_test(test_closed_forms)
vsaopt_test(test_pmp)
vsaopt_test(test_section3_claims)
vsaopt_test(test_sto_gradients)
vsaopt_test(test_sto)
vsaopt_test(test_sweep)
vsaopt_test(test_sweep_journal)
vsaopt_test(test_design)
vsaopt_test(test_design_cli)
add_dependencies(test_design_cli vsaopt_cli)
vsaopt_test(test_sweep_resume)
add_dependencies(test_sweep_resume vsaopt_cli)
vsaopt_test(test_stiffness_adjustment)
vsaopt_test(test_figures)
vsaopt_test(test_collocation)
# The same tests with each NLP solver forced (the default picks one per NLP).
foreach(nlp internal ipopt)
  gtest_discover_tests(test_collocation DISCOVERY_TIMEOUT 60 TEST_PREFIX "${nlp}."
                       PROPERTIES ENVIRONMENT "VSAOPT_TEST_NLP=${nlp}")
endforeach()
vsaopt_test(test_interior_point)
# A fixed seed keeps CI reproducible; run the binary with RC_PARAMS="seed=..." to explore.
vsaopt_test(test_properties ENVIRONMENT "RC_PARAMS=seed=20261212 max_success=200")
target_link_libraries(test_properties PRIVATE rapidcheck)
vsaopt_test(test_chain_dynamics)
target_link_libraries(test_chain_dynamics PRIVATE ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model)
vsaopt_test(test_arm_model)
vsaopt_test(test_arm_loader)
vsaopt_test(test_arm_simulate)
vsaopt_test(test_arm_switching)
vsaopt_test(test_arm_collocation)
vsaopt_test(test_certificate)
vsaopt_test(test_budgets)
vsaopt_test(test_crosscheck)
# Issue 13's randomized set: the discovered test runs its first 40 cases, the four
# crosscheck_full shards the other 160 of the 200 (40 each: one case runs on one core, so ctest's
# two jobs halve the stage's wall time). CI's release stage runs them all; the sanitizer preset
# leaves them out (ASan is ~20x slower, and the code is the same).
foreach(shard RANGE 1 4)
  math(EXPR first "40 * ${shard}")
  math(EXPR last "40 * ${shard} + 40")
  add_test(NAME crosscheck_full_${shard} COMMAND test_crosscheck)
  set_tests_properties(crosscheck_full_${shard} PROPERTIES
                       ENVIRONMENT
                       "VSAOPT_CROSSCHECK_COUNT=200;VSAOPT_CROSSCHECK_FIRST=${first};VSAOPT_CROSSCHECK_LAST=${last}"
                       LABELS crosscheck_full TIMEOUT 1500)
endforeach()
vsaopt_test(test_bad_inputs)
add_dependencies(test_bad_inputs vsaopt_cli)
vsaopt_test(test_cli)
add_dependencies(test_cli vsaopt_cli)
vsaopt_test(test_reproduce)
add_dependencies(test_reproduce vsaopt_cli)

# find_package(vsaopt) from an installed tree, built by a tiny consumer project.
add_test(NAME install_and_consume
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DGENERATOR=${CMAKE_GENERATOR}
    "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DEXE_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 300)
# Sweeps and designs over MPI (issue 18): mpirun on this machine, 3 ranks on 2 cores.
if(VSAOPT_MPI_FOUND)
  # A hang in MPI (a rank waiting for one that is gone) fails the test, not the CI run's clock.
  vsaopt_test(test_mpi_sweep TIMEOUT 240)
  target_compile_definitions(test_mpi_sweep PRIVATE VSAOPT_MPIEXEC="${MPIEXEC_EXECUTABLE}"
    VSAOPT_CLI_FAULT_INJECTION="$<TARGET_FILE:vsaopt_cli_fault_injection>")
  add_dependencies(test_mpi_sweep vsaopt_cli vsaopt_cli_fault_injection)
endif()
