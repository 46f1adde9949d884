file(GLOB QBAL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM QBAL_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
# The verbs and their options as a library, so that the CLI fuzz target (fuzz/fuzz_cli_args.cpp)
# parses with the very options the qbal executable (main.cpp on top of it) registers.
add_library(qbal_cli_commands STATIC ${QBAL_CLI_SOURCES})
target_include_directories(qbal_cli_commands PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(qbal_cli_commands PUBLIC QBAL_VERSION="${PROJECT_VERSION}")
target_link_libraries(qbal_cli_commands PUBLIC qbal fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads
                      PRIVATE qbal_warnings)
add_executable(qbal_cli main.cpp)
set_target_properties(qbal_cli PROPERTIES OUTPUT_NAME qbal RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(qbal_cli PRIVATE qbal_cli_commands qbal_warnings)
install(TARGETS qbal_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(QBAL_MPI_ENABLED)
  # On the verbs' library, where mpi_world.cpp is compiled, not on main.cpp's executable alone.
  # OMPI_SKIP_MPICXX: the C API only; OpenMPI's deprecated C++ bindings are not wanted.
  target_compile_definitions(qbal_cli_commands PRIVATE QBAL_MPI=1 OMPI_SKIP_MPICXX=1)
  target_link_libraries(qbal_cli_commands PUBLIC MPI::MPI_C)
endif()
