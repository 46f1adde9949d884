# One executable per test file. tests/unit: fast, per header. tests/verification: checks against
# independent references (quadrature, propagation, brute force); files named *_slow.cpp get the
# label "slow": CI runs them in the ci build, not again under the sanitizers (a 40-minute CI budget).
# tests/cli: drive the qbal binary (QBAL_CLI points at it).
find_package(GTest REQUIRED)
include(GoogleTest)

function(qbal_add_test_dir dir label)
  file(GLOB files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  foreach(file ${files})
    get_filename_component(name ${file} NAME_WE)
    set(target ${dir}_${name})
    add_executable(${target} ${file})
    target_link_libraries(${target} PRIVATE qbal GTest::gtest_main fmt::fmt nlohmann_json::nlohmann_json
                          NLopt::nlopt_cxx PkgConfig::IPOPT Boost::headers tomlplusplus::tomlplusplus
                          Threads::Threads qbal_warnings)
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${target} PRIVATE
      QBAL_CLI="$<TARGET_FILE:qbal_cli>"
      QBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      QBAL_BUILT_WITH_MPI=$<BOOL:${QBAL_MPI_ENABLED}>)
    add_dependencies(${target} qbal_cli)
    # tests/unit/test_cli_*.cpp test the command-line front's library, one header each.
    if(name MATCHES "^test_cli_")
      target_link_libraries(${target} PRIVATE qbal_cli_commands)
    endif()
    gtest_discover_tests(${target} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
    # A second label cannot go through PROPERTIES (it spreads "unit;slow" into LABELS unit and a
    # stray "slow"); a script run after the discovered tests are defined sets both on each of them.
    if(name MATCHES "_slow$")
      set(script "${CMAKE_CURRENT_BINARY_DIR}/${target}_labels.cmake")
      file(WRITE "${script}" "foreach(test IN LISTS ${target}_TESTS)\n"
                             "  set_tests_properties(\"\${test}\" PROPERTIES LABELS \"${label};slow\")\n"
                             "endforeach()\n")
      set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
    endif()
  endforeach()
endfunction()

qbal_add_test_dir(unit unit)
qbal_add_test_dir(verification verification)
qbal_add_test_dir(cli cli)

# Only the LP cross-check of the charge profiles links COIN-OR Clp (the library does not need it).
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
target_link_libraries(verification_test_charge_profile_lp PRIVATE PkgConfig::CLP)

# The CMake package itself: install, then find_package(qbal) from a separate project.
add_test(NAME package_consumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/run.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package_consumer PROPERTIES LABELS "package")
