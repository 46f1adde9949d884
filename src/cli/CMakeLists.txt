add_executable(qbal_cli main.cpp eval_command.cpp output.cpp)
set_target_properties(qbal_cli PROPERTIES OUTPUT_NAME qbal RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(qbal_cli PRIVATE QBAL_VERSION="${PROJECT_VERSION}")
target_link_libraries(qbal_cli PRIVATE qbal fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json qbal_warnings)
