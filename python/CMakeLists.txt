# The Python package `animkit`: the _animkit extension (pybind11, against Debian's python3) and
# the pure-Python files, laid out in ${PROJECT_BINARY_DIR}/python/animkit so that
# PYTHONPATH=build/python imports it from the build tree; `cmake --install` puts the same
# package into ${ANIMKIT_PYTHON_INSTALL_DIR} under the prefix.
# Debian's interpreter (its python3-numpy, python3-distributed), not whichever python3 is first
# on PATH; -DPython_EXECUTABLE=... chooses another.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
set(ANIMKIT_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the animkit Python package, relative to the prefix")
set(pkg ${PROJECT_BINARY_DIR}/python/animkit)
set(ANIMKIT_PYTHON_EXECUTABLE ${Python_EXECUTABLE} CACHE INTERNAL "The interpreter the module is built for")

file(GLOB binding_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(_animkit MODULE ${binding_srcs})
target_link_libraries(_animkit PRIVATE animkit)
target_include_directories(_animkit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(_animkit PRIVATE ${ANIMKIT_WARNINGS})
set_target_properties(_animkit PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${pkg})
if(ANIMKIT_PCH)
  target_precompile_headers(_animkit PRIVATE <pybind11/pybind11.h> <pybind11/numpy.h> <pybind11/stl.h>
                            <Eigen/Core> <Eigen/Geometry>)
endif()

# The .py files are copied at build time (edits reach the build tree without reconfiguring).
file(GLOB py_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/animkit/*.py)
set(py_copies "")
foreach(f IN LISTS py_srcs)
  get_filename_component(name ${f} NAME)
  if(name STREQUAL "_config.py")
    continue()
  endif()
  add_custom_command(OUTPUT ${pkg}/${name} COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${pkg}/${name}
                     DEPENDS ${f} VERBATIM)
  list(APPEND py_copies ${pkg}/${name})
endforeach()
add_custom_target(animkit_python_files ALL DEPENDS ${py_copies})
add_dependencies(_animkit animkit_python_files)

# _config.py tells the package where its animkit executable is (the batch runner runs it): the
# build tree's, or, installed, the one in the prefix's bin/ (found relative to the package).
if(TARGET animkit_cli)
  file(GENERATE OUTPUT ${pkg}/_config.py CONTENT
       "def cli_path():\n    return \"$<TARGET_FILE:animkit_cli>\"\n")
  file(RELATIVE_PATH bin_from_pkg ${CMAKE_INSTALL_PREFIX}/${ANIMKIT_PYTHON_INSTALL_DIR}/animkit
       ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR})
  file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/python/install/_config.py CONTENT
       "import os\n\n\ndef cli_path():\n    return os.path.join(os.path.dirname(os.path.abspath(__file__)), \"${bin_from_pkg}\", \"animkit\")\n")
  install(FILES ${PROJECT_BINARY_DIR}/python/install/_config.py DESTINATION ${ANIMKIT_PYTHON_INSTALL_DIR}/animkit)
  target_compile_definitions(animkit_cli PRIVATE
    ANIMKIT_PYTHON_EXECUTABLE="${Python_EXECUTABLE}"
    ANIMKIT_PYTHON_BUILD_DIR="${PROJECT_BINARY_DIR}/python"
    ANIMKIT_PYTHON_FROM_BIN="../${ANIMKIT_PYTHON_INSTALL_DIR}")
endif()
install(TARGETS _animkit LIBRARY DESTINATION ${ANIMKIT_PYTHON_INSTALL_DIR}/animkit)
install(FILES ${py_srcs} DESTINATION ${ANIMKIT_PYTHON_INSTALL_DIR}/animkit)
