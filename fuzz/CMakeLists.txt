# libFuzzer targets (clang only), one per reader. Each corpus is made at test time from the
# real assets in ../shared/data plus truncations of them, and the hostile generators' variants
# (tests/hostile/hostile_inputs.py --emit-corpus <name>); nothing is stored in the repository.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ANIMKIT_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
endif()
get_filename_component(ANIMKIT_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(ANIMKIT_FUZZ_SECONDS 45 CACHE STRING "Seconds of mutation per fuzz target in the test suite")

# animkit_fuzz_target(name GLOBS glob... [SEEDS script] [HOSTILE reader]): builds <name>_fuzz from
# <name>_fuzz.cpp and adds two tests: fuzz.<name>.corpus (make the seeds; HOSTILE, <name> unless
# given, names the hostile_inputs.py reader whose variants join them) and fuzz.<name>.run (every seed, then
# mutations for ANIMKIT_FUZZ_SECONDS). A crash fails the test and leaves crash-* here.
function(animkit_fuzz_target name)
  cmake_parse_arguments(F "" "SEEDS;HOSTILE" "GLOBS" ${ARGN})
  if(NOT F_HOSTILE)
    set(F_HOSTILE ${name})
  endif()
  add_executable(${name}_fuzz ${name}_fuzz.cpp)
  target_link_libraries(${name}_fuzz PRIVATE animkit)
  target_include_directories(${name}_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/${name}_corpus)
  add_test(NAME fuzz.${name}.corpus
           COMMAND ${CMAKE_COMMAND} -DSHARED=${ANIMKIT_SHARED_DIR} -DSOURCE=${PROJECT_SOURCE_DIR} -DOUT=${corpus} "-DGLOBS=${F_GLOBS}" "-DSEEDS=${F_SEEDS}" -DHOSTILE=${F_HOSTILE}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cmake)
  set_tests_properties(fuzz.${name}.corpus PROPERTIES FIXTURES_SETUP ${name}_corpus LABELS fuzz)
  add_test(NAME fuzz.${name}.run
           COMMAND ${name}_fuzz -max_total_time=${ANIMKIT_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
                   -max_len=400000 -print_final_stats=1 ${corpus}
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz.${name}.run PROPERTIES FIXTURES_REQUIRED ${name}_corpus LABELS fuzz TIMEOUT 300)
endfunction()

animkit_fuzz_target(gltf GLOBS "data/gltf/*.glb" "data/gltf/*.gltf")
animkit_fuzz_target(bvh GLOBS "data/bvh/*.bvh" "data/gltf/blender/*.bvh")
animkit_fuzz_target(c3d GLOBS "data/markers/*.c3d")
animkit_fuzz_target(trc GLOBS "data/markers/*.trc")
animkit_fuzz_target(osim GLOBS "data/markers/*.osim")
animkit_fuzz_target(asf GLOBS "data/markers/*.asf")
# AMC motion is read against a skeleton: CMU subject 01's, whose take 01_01 seeds it.
animkit_fuzz_target(amc GLOBS "data/markers/*.amc")
target_compile_definitions(amc_fuzz PRIVATE ANIMKIT_FUZZ_ASF="${ANIMKIT_SHARED_DIR}/data/markers/cmu_01_01/01.asf")
# No OBJ files in the shared data: obj_seeds.cmake writes small cages and meshes instead.
animkit_fuzz_target(obj GLOBS "data/*.obj" SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/obj_seeds.cmake)
animkit_fuzz_target(iktasks GLOBS "data/markers/*.xml")
# OpenSim motions (.mot, .sto) are read, then made into a clip on arm26 when their columns are its.
animkit_fuzz_target(mot GLOBS "data/markers/*.mot" "data/markers/*.sto")
target_compile_definitions(mot_fuzz PRIVATE ANIMKIT_FUZZ_OSIM="${ANIMKIT_SHARED_DIR}/data/markers/opensim/arm26/arm26.osim")
# Marker sets are read against a skeleton: CMU 01_01's, whose joints the shipped sets name.
animkit_fuzz_target(markerset SEEDS ${CMAKE_CURRENT_SOURCE_DIR}/markerset_seeds.cmake)
target_compile_definitions(markerset_fuzz PRIVATE ANIMKIT_FUZZ_SKELETON="${ANIMKIT_SHARED_DIR}/data/bvh/cmu/01_01.bvh")
