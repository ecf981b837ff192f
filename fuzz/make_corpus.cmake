# Seeds for a fuzz target (cmake -P; deterministic): the real assets matching GLOBS under
# SHARED, each cut to at most 400 kB (libFuzzer's -max_len), plus cuts at 1/8, 3/8 and 7/8 of
# that length, written to OUT; with HOSTILE (a reader name: gltf, bvh, c3d, ...) also the main
# input of every case tests/hostile/hostile_inputs.py generates for that reader (up to 400 kB).
# libFuzzer mutates from there.
file(REMOVE_RECURSE ${OUT})
file(MAKE_DIRECTORY ${OUT})
set(assets "")
foreach(g ${GLOBS})
  file(GLOB_RECURSE found ${SHARED}/${g})
  list(APPEND assets ${found})
endforeach()
# SEEDS (optional): a script that writes generated seeds into OUT, for formats the shared data
# has no files of.
if(SEEDS)
  include(${SEEDS})
endif()
if(NOT assets AND NOT SEEDS)
  message(FATAL_ERROR "no seeds for ${GLOBS} under ${SHARED}: the shared data is missing")
endif()
set(i 0)
foreach(a ${assets})
  file(SIZE ${a} size)
  if(size GREATER 400000)
    set(size 400000)
  endif()
  math(EXPR i "${i} + 1")
  foreach(frac 1 3 7 8)
    math(EXPR cut "${size} * ${frac} / 8")
    execute_process(COMMAND head -c ${cut} ${a} OUTPUT_FILE ${OUT}/seed_${i}_${frac})
  endforeach()
endforeach()
message(STATUS "corpus: ${i} assets and their truncations in ${OUT}")
# HOSTILE (optional): the hostile-input generators' variants for this reader (python3, stdlib only).
if(HOSTILE)
  find_program(ANIMKIT_PYTHON3 python3)
  if(NOT ANIMKIT_PYTHON3)
    message(STATUS "corpus: python3 not found, no hostile-input seeds for ${HOSTILE}")
  else()
    execute_process(COMMAND ${ANIMKIT_PYTHON3} ${SOURCE}/tests/hostile/hostile_inputs.py --data ${SHARED}/data
                            --emit-corpus ${HOSTILE} ${OUT}
                    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "hostile_inputs.py --emit-corpus ${HOSTILE} failed (${rc}):\n${out}\n${err}")
    endif()
    message(STATUS "corpus: ${out}")
  endif()
endif()
