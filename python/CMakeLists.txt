# The Python package qbal: the extension qbal._core (src/bindings.cpp) next to the pure-Python
# layer (qbal/*.py), assembled in ${PROJECT_BINARY_DIR}/python/qbal so that the build directory's
# python/ can go on sys.path as it is (docs/python.md says how `import qbal` finds it).
set(QBAL_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/qbal)

pybind11_add_module(qbal_python MODULE src/bindings.cpp)
target_link_libraries(qbal_python PRIVATE qbal qbal_warnings Threads::Threads)
set_target_properties(qbal_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${QBAL_PYTHON_PACKAGE_DIR})

# The pure-Python files are copied at configure time; CMake re-runs when one of them changes.
file(GLOB QBAL_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/qbal/*)
foreach(file ${QBAL_PYTHON_FILES})
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${QBAL_PYTHON_PACKAGE_DIR}/${name} COPYONLY)
endforeach()
