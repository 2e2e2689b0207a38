# The library in two layers. The core — the model, the simulator, the problem, the arm's chain
# and input/output: everything that reads, checks, reports and simulates a problem — and the
# solvers (PMP, switching-time optimization, collocation and its NLP solver, the dispatch,
# sweeps, the paper's reproduction) on top of it. The core calls no solver code (io's paper
# report and plots take repro/'s result types, from headers only) and links none of NLopt, IPOPT
# and TBB. The fuzz build compiles only the core (vsaopt_core below, ~40 % of the library's
# compile time) and links all of it: a core file that calls a solver breaks that build's link.
set(VSAOPT_CORE_SOURCES
  model/state_layout.cpp
  model/joint_params.cpp
  model/monotone_cubic.cpp
  model/spring_table.cpp
  model/spring.cpp
  model/joint_model.cpp
  model/presets.cpp
  model/stiffness_law.cpp
  model/time_scale.cpp
  sim/control_schedule.cpp
  sim/deadline.cpp
  sim/trajectory.cpp
  sim/exact_propagator.cpp
  sim/simulate.cpp
  sim/simulate_exact.cpp
  sim/simulate_adaptive.cpp
  sim/simulate_runge_kutta.cpp
  sim/joint_work.cpp
  ocp/status.cpp
  ocp/optimality.cpp
  ocp/objective.cpp
  ocp/problem.cpp
  ocp/run_control.cpp
  ocp/solution.cpp
  ocp/arm_evaluate.cpp
  chain/rigid_chain.cpp
  chain/rigid_body_dynamics.cpp
  chain/urdf_chain.cpp
  chain/arm_model.cpp
  io/input_error.cpp
  io/units.cpp
  io/yaml_reader.cpp
  io/problem_loader.cpp
  io/arm_loader.cpp
  io/arm_outputs.cpp
  io/arm_command.cpp
  io/outputs.cpp
  io/atomic_files.cpp
  io/plots.cpp
  io/report.cpp
  version.cpp
)
set(VSAOPT_SOLVER_SOURCES
  pmp/resonant_law.cpp
  pmp/modal_switching.cpp
  pmp/linear_costates.cpp
  pmp/linear_pmp.cpp
  pmp/closed_forms.cpp
  pmp/costates_along.cpp
  pmp/certificate.cpp
  sto/sensitivity.cpp
  sto/arm_sensitivity.cpp
  sto/arm_switching_time.cpp
  sto/arm_shooting.cpp
  sto/starts.cpp
  sto/local_search.cpp
  sto/switching_time.cpp
  sto/stiffness_adjustment.cpp
  sto/velocity_window.cpp
  collocation/mesh.cpp
  collocation/joint_transcription.cpp
  collocation/hermite_simpson.cpp
  collocation/ipopt_adapter.cpp
  collocation/refinement_loop.cpp
  collocation/collocation.cpp
  collocation/arm_transcription.cpp
  collocation/arm_collocation.cpp
  nlp/kkt_system.cpp
  nlp/slack_form.cpp
  nlp/interior_point.cpp
  solve/solve.cpp
  solve/arm_solve.cpp
  solve/simulate_command.cpp
  sweep/sweep.cpp
  sweep/shard.cpp
  sweep/journal.cpp
  design/design_spec.cpp
  design/design.cpp
  design/design_outputs.cpp
  repro/paper_setups.cpp
  repro/figures.cpp
  repro/figures_collocation.cpp
  repro/paper_run.cpp
  repro/reproduce.cpp
)
add_library(vsaopt SHARED ${VSAOPT_CORE_SOURCES} ${VSAOPT_SOLVER_SOURCES})
add_library(vsaopt::vsaopt ALIAS vsaopt)

# The commit and the errata list, for the reproduction report. Configure re-runs when either
# changes (a new commit moves HEAD's ref), so the report never names a stale commit.
execute_process(COMMAND git rev-parse --short HEAD
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE VSAOPT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE VSAOPT_DIRTY OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT VSAOPT_COMMIT)
  set(VSAOPT_COMMIT "unknown (not a git checkout)")
elseif(VSAOPT_DIRTY)
  string(APPEND VSAOPT_COMMIT " + uncommitted changes")
endif()
file(READ ${PROJECT_SOURCE_DIR}/docs/errata.md VSAOPT_ERRATA)
configure_file(build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/vsaopt/build_info.hpp @ONLY)
set(git_watch ${PROJECT_SOURCE_DIR}/docs/errata.md)
foreach(f .git/HEAD .git/refs/heads/main .git/packed-refs .git/index)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${f})
    list(APPEND git_watch ${PROJECT_SOURCE_DIR}/${f})
  endif()
endforeach()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${git_watch})
# What the library and the fuzz build's core both compile with.
function(vsaopt_compile_settings target)
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE ${VSAOPT_WARNINGS})
  target_link_libraries(${target}
    PUBLIC Eigen3::Eigen
    PRIVATE yaml-cpp nlohmann_json::nlohmann_json Boost::headers SUNDIALS::cvodes_shared
            SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
            SUNDIALS::sunlinsoldense_shared urdfdom::urdfdom_model)
endfunction()
vsaopt_compile_settings(vsaopt)
target_link_libraries(vsaopt PRIVATE NLopt::nlopt PkgConfig::IPOPT TBB::tbb)  # the solvers' own
set_target_properties(vsaopt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                        EXPORT_NAME vsaopt)

if(VSAOPT_BUILD_FUZZERS)
  # The loader's fuzz target needs the core only (fuzz/CMakeLists.txt).
  add_library(vsaopt_core STATIC ${VSAOPT_CORE_SOURCES})
  vsaopt_compile_settings(vsaopt_core)
endif()
