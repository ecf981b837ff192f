# libFuzzer targets (clang only). The corpus is made at build time from the real assets in
# ../shared/data plus truncated and bit-flipped variants of them; nothing is stored in the repo.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ANIMKIT_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
endif()
add_executable(gltf_fuzz gltf_fuzz.cpp)
target_link_libraries(gltf_fuzz PRIVATE animkit)
target_link_options(gltf_fuzz PRIVATE -fsanitize=fuzzer)

get_filename_component(ANIMKIT_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
set(corpus ${CMAKE_CURRENT_BINARY_DIR}/gltf_corpus)
add_test(NAME fuzz.gltf.corpus
         COMMAND ${CMAKE_COMMAND} -DSHARED=${ANIMKIT_SHARED_DIR} -DOUT=${corpus} -P ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.cmake)
set_tests_properties(fuzz.gltf.corpus PROPERTIES FIXTURES_SETUP gltf_corpus LABELS fuzz)
# A short run: every seed, then mutations, for a fixed time. Any crash fails the test and
# leaves the reproducer (crash-*) in the build directory.
set(ANIMKIT_FUZZ_SECONDS 45 CACHE STRING "Seconds of mutation per fuzz target in the test suite")
add_test(NAME fuzz.gltf.run
         COMMAND gltf_fuzz -max_total_time=${ANIMKIT_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048 -max_len=400000
                 -print_final_stats=1 ${corpus}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(fuzz.gltf.run PROPERTIES FIXTURES_REQUIRED gltf_corpus LABELS fuzz TIMEOUT 300)
