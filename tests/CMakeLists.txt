find_package(GTest REQUIRED)
include(GoogleTest)

# Shared data (third-party assets) lives beside the repository, never inside it.
get_filename_component(ANIMKIT_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)

# One test binary per module, mirroring src/animkit/<module>.
function(animkit_module_tests module)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${module}_tests ${srcs})
  target_link_libraries(${module}_tests PRIVATE animkit GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  target_include_directories(${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${module}_tests PRIVATE
    ANIMKIT_SHARED_DIR="${ANIMKIT_SHARED_DIR}"
    ANIMKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ANIMKIT_CLI_PATH="$<TARGET_FILE:animkit_cli>")
  add_dependencies(${module}_tests animkit_cli)
  # One precompiled header of GoogleTest, Eigen and nlohmann-json for every test binary (they
  # share their flags, so the first one's is reused).
  if(ANIMKIT_PCH)
    if(NOT TARGET animkit_test_pch)
      add_library(animkit_test_pch OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/pch.cpp)
      target_link_libraries(animkit_test_pch PRIVATE animkit GTest::gtest nlohmann_json::nlohmann_json)
      target_include_directories(animkit_test_pch PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
      target_compile_definitions(animkit_test_pch PRIVATE
        ANIMKIT_SHARED_DIR="${ANIMKIT_SHARED_DIR}"
        ANIMKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        ANIMKIT_CLI_PATH="$<TARGET_FILE:animkit_cli>")
      target_precompile_headers(animkit_test_pch PRIVATE <gtest/gtest.h> <Eigen/Core> <Eigen/Geometry> <nlohmann/json.hpp>
                                <string> <vector> <functional> <filesystem>)
    endif()
    target_precompile_headers(${module}_tests REUSE_FROM animkit_test_pch)
  endif()
  gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()

foreach(m core curves clips skeleton deform scene io ik mocap retarget blend procedural cli render)
  animkit_module_tests(${m})
endforeach()

# BVH agreement with the independent three.js-based reference (tools/reference/README.md):
# `animkit pose FILE.bvh --frame N --json` at 8 frames of every shared BVH within 1e-6 of the
# skeleton height (tests/io/bvh_reference_test.cpp checks every frame through the library).
find_program(NODE_EXECUTABLE node)
if(NODE_EXECUTABLE)
  add_test(NAME reference.bvh_agrees_with_three_js
           COMMAND ${NODE_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/reference/compare_bvh.mjs $<TARGET_FILE:animkit_cli>
                   --tol 1e-6 --per-file 8 --data ${ANIMKIT_SHARED_DIR}/data
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(reference.bvh_agrees_with_three_js PROPERTIES LABELS "io;reference" TIMEOUT 300)
else()
  message(WARNING "node not found: the reference agreement tests are not registered (scripts/setup-deps.sh installs it)")
endif()

# The Python module and the batch runner (tests/python, pytest from Debian), one CTest entry per
# file, against the build tree's package and CLI.
if(ANIMKIT_PYTHON)
  file(GLOB py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(f IN LISTS py_tests)
    get_filename_component(name ${f} NAME_WE)
    string(REGEX REPLACE "^test_" "" name ${name})
    add_test(NAME python.${name}
             COMMAND ${ANIMKIT_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${f}
             WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 900 ENVIRONMENT
      "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR}/python;ANIMKIT_CLI=$<TARGET_FILE:animkit_cli>")
  endforeach()
endif()

# Hostile inputs: every reader fed truncated, flipped, oversized, deeply nested, cyclic,
# non-finite, non-UTF-8 and path-escaping variants through the CLI under resource limits
# (tests/hostile/hostile_inputs.py; --only SUBSTRING and --list select cases).
# Debian's interpreter (scripts/test installs python3), standard library only.
find_program(ANIMKIT_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT ANIMKIT_PYTHON3)
  find_program(ANIMKIT_PYTHON3 NAMES python3)
endif()
if(ANIMKIT_PYTHON3)
  add_test(NAME hostile.inputs COMMAND ${ANIMKIT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/hostile/hostile_inputs.py --cli $<TARGET_FILE:animkit_cli> --data ${ANIMKIT_SHARED_DIR}/data)
  set_tests_properties(hostile.inputs PROPERTIES LABELS "cli;hostile" TIMEOUT 900)
  # docs/ARCHITECTURE.md's dependency table against CMakeLists.txt and the includes.
  add_test(NAME docs.architecture_matches_the_code
           COMMAND ${ANIMKIT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_architecture.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs.architecture_matches_the_code PROPERTIES LABELS docs)
else()
  message(WARNING "python3 not found: the hostile-input suite is not registered (scripts/test installs it)")
endif()
