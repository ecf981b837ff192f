# Seeds for obj_fuzz (included by make_corpus.cmake with OUT set): a closed cube cage, an open
# one, an inward one, a polygon mesh with every face-reference form, and malformed lines.
set(cube "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n")
file(WRITE ${OUT}/obj_cube.obj "# closed cube\no cage\n${cube}f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n")
file(WRITE ${OUT}/obj_open.obj "${cube}f 1 4 3\nf 1 3 2\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\n")
file(WRITE ${OUT}/obj_inward.obj "${cube}f 1 3 4\nf 1 2 3\nf 5 7 6\nf 5 8 7\nf 1 6 2\nf 1 5 6\nf 2 7 3\nf 2 6 7\nf 3 8 4\nf 3 7 8\nf 4 5 1\nf 4 8 5\n")
file(WRITE ${OUT}/obj_forms.obj "mtllib a.mtl\nv 0 0 0 1\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\ng g1\ns 1\nusemtl m\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -3//1 -2//1\nf 1/1 2/1 \\\n 4/1\nl 1 2\np 3\n")
file(WRITE ${OUT}/obj_bad.obj "v 0 0 0\nv 1e999 0 0\nv 1 x 2\nf 1 2\nf 0 1 2\nf 1 2 99\ncurv 0 1\n")
