add_library(vsaopt SHARED
  model/state_layout.cpp
  model/joint_params.cpp
  model/spring.cpp
  model/joint_model.cpp
  model/presets.cpp
  model/stiffness_law.cpp
  sim/control_schedule.cpp
  sim/trajectory.cpp
  sim/exact_propagator.cpp
  sim/simulate.cpp
  sim/simulate_exact.cpp
  sim/simulate_adaptive.cpp
  sim/joint_work.cpp
  ocp/status.cpp
  ocp/problem.cpp
  ocp/solution.cpp
  pmp/resonant_law.cpp
  pmp/modal_switching.cpp
  pmp/linear_costates.cpp
  pmp/linear_pmp.cpp
  pmp/closed_forms.cpp
  pmp/costates_along.cpp
  sto/sensitivity.cpp
  sto/switching_time.cpp
  sto/stiffness_adjustment.cpp
  sto/velocity_window.cpp
  collocation/mesh.cpp
  collocation/hermite_simpson.cpp
  collocation/ipopt_adapter.cpp
  collocation/collocation.cpp
  solve/solve.cpp
  sweep/sweep.cpp
  repro/figures.cpp
  repro/figures_collocation.cpp
  io/input_error.cpp
  io/units.cpp
  io/yaml_reader.cpp
  io/problem_loader.cpp
  io/outputs.cpp
  io/atomic_files.cpp
)
add_library(vsaopt::vsaopt ALIAS vsaopt)
set_target_properties(vsaopt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                        EXPORT_NAME vsaopt)
target_include_directories(vsaopt PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vsaopt PUBLIC cxx_std_20)
target_compile_options(vsaopt PRIVATE ${VSAOPT_WARNINGS})
target_link_libraries(vsaopt
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json Boost::headers
          NLopt::nlopt PkgConfig::IPOPT TBB::tbb SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
