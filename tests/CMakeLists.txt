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
  target_include_directories(${module}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${module}_tests PRIVATE
    ANIMKIT_SHARED_DIR="${ANIMKIT_SHARED_DIR}"
    ANIMKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ANIMKIT_CLI_PATH="$<TARGET_FILE:animkit_cli>")
  add_dependencies(${module}_tests animkit_cli)
  gtest_discover_tests(${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endfunction()

foreach(m core curves clips skeleton deform scene io ik mocap cli render)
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

# Hostile inputs: every reader fed truncated, flipped, oversized, deeply nested, cyclic,
# non-finite, non-UTF-8 and path-escaping variants through the CLI under resource limits
# (tests/hostile/hostile_inputs.py; --only SUBSTRING and --list select cases).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME hostile.inputs COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/hostile/hostile_inputs.py --cli $<TARGET_FILE:animkit_cli> --data ${ANIMKIT_SHARED_DIR}/data)
  set_tests_properties(hostile.inputs PROPERTIES LABELS "cli;hostile" TIMEOUT 900)
endif()
