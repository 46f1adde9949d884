# Google Benchmark programs: bench/bench_*.cpp, one executable each. Run them from a Release build.
find_package(benchmark REQUIRED)
file(GLOB files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(file ${files})
  get_filename_component(name ${file} NAME_WE)
  add_executable(${name} ${file})
  target_link_libraries(${name} PRIVATE qbal benchmark::benchmark Threads::Threads fmt::fmt qbal_warnings)
  # tests/support: the seeded orbit populations that the tests of the same code draw.
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  # The bundled problems, found from any directory (__FILE__ is relative under ccache's basedir).
  target_compile_definitions(${name} PRIVATE QBAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endforeach()
