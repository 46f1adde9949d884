add_library(qbal
  balance.cpp
  environment.cpp
  errors.cpp
  evaluation.cpp
  forces.cpp
  gauss_equations.cpp
  law_set.cpp
  orbit.cpp
  peak.cpp
  quadrature_laws.cpp
)
add_library(qbal::qbal ALIAS qbal)
target_include_directories(qbal PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(qbal PUBLIC Eigen3::Eigen PRIVATE fmt::fmt qbal_warnings)
target_compile_features(qbal PUBLIC cxx_std_20)

add_subdirectory(cli)
