# Every src/*.cpp is part of the library; keep each one compiling when you save it.
file(GLOB QBAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(qbal ${QBAL_SOURCES})
add_library(qbal::qbal ALIAS qbal)
target_include_directories(qbal PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(qbal
  PUBLIC Eigen3::Eigen
  PRIVATE fmt::fmt tomlplusplus::tomlplusplus NLopt::nlopt_cxx PkgConfig::IPOPT Boost::headers Threads::Threads qbal_warnings)
target_compile_features(qbal PUBLIC cxx_std_20)

add_subdirectory(cli)
