# Every src/*.cpp is part of the library; keep each one compiling when you save it.
file(GLOB QBAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qbal ${QBAL_SOURCES})
add_library(qbal::qbal ALIAS qbal)
# fast-math for this one file: glibc declares its vector sin and cos only under it (see the file).
set_source_files_properties(vector_trig.cpp PROPERTIES COMPILE_OPTIONS "-ffast-math;-ftree-vectorize")
# No errno from sqrt in the batch kernel: with it, every square root is a branch to a library call
# and the loop stays scalar (see batch_peak.cpp). Nothing in qbal reads errno. No trapping math
# either: GCC will not turn a comparison that might trap (e < 1e-12, the statuses' test) into a
# vector select, and qbal never unmasks a floating-point exception.
set_source_files_properties(batch_peak.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
# src/*.hpp: helpers of the library's own (worker threads, large pages, CSV fields) that the command
# line and the tests share; in the build tree only, never installed.
target_include_directories(qbal PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(qbal
  PUBLIC Eigen3::Eigen
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus NLopt::nlopt_cxx PkgConfig::IPOPT Boost::headers Threads::Threads
          $<BUILD_INTERFACE:qbal_warnings>)
target_compile_features(qbal PUBLIC cxx_std_20)


include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS qbal EXPORT qbalTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/qbal DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT qbalTargets NAMESPACE qbal:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/qbal)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/qbalConfig.cmake.in
  ${PROJECT_BINARY_DIR}/qbalConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/qbal)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/qbalConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/qbalConfig.cmake ${PROJECT_BINARY_DIR}/qbalConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/qbal)

add_subdirectory(cli)
