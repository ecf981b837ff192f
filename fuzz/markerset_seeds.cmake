# Seeds for the marker-set fuzzer: the repository's own marker sets (data/markersets), as the
# shared data has none.
file(GLOB sets ${SOURCE}/data/markersets/*.json)
set(k 0)
foreach(s ${sets})
  math(EXPR k "${k} + 1")
  configure_file(${s} ${OUT}/markerset_${k}.json COPYONLY)
endforeach()
