# An out-of-tree project that uses an installed animkit (scripts/test builds it against a
# temporary prefix): find_package(animkit), link, run on a real asset.
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=PREFIX [-DCONSUMER_CORE_ONLY=ON]
cmake_minimum_required(VERSION 3.20)
project(animkit_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
option(CONSUMER_CORE_ONLY "Use only the core modules (an animkit built without render and mocap)" OFF)

if(CONSUMER_CORE_ONLY)
  # The core package must not need Ceres or OSMesa: neither is looked for.
  find_package(animkit 0.1 REQUIRED COMPONENTS core curves clips skeleton deform scene io ik blend retarget procedural)
  if(TARGET animkit::mocap OR TARGET animkit::render)
    message(FATAL_ERROR "a core-only animkit exports mocap or render")
  endif()
  add_executable(consumer main.cpp)
  target_link_libraries(consumer PRIVATE animkit::io animkit::ik animkit::blend animkit::retarget animkit::procedural)
else()
  find_package(animkit 0.1 REQUIRED COMPONENTS mocap render)
  add_executable(consumer main.cpp)
  target_compile_definitions(consumer PRIVATE CONSUMER_FULL=1)
  target_link_libraries(consumer PRIVATE animkit::animkit)
endif()
