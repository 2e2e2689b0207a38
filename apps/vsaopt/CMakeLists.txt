add_executable(vsaopt_cli main.cpp arm_commands.cpp picture_commands.cpp progress_line.cpp
                          stop_signals.cpp sweep_commands.cpp sweep_progress.cpp
                          design_command.cpp)
set_target_properties(vsaopt_cli PROPERTIES OUTPUT_NAME vsaopt
                                            RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(vsaopt_cli PRIVATE ${VSAOPT_WARNINGS})
target_link_libraries(vsaopt_cli PRIVATE vsaopt CLI11::CLI11 nlohmann_json::nlohmann_json)
