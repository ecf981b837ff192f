# What Blender makes of a glTF file, as JSON: run headless as
#   blender -b --factory-startup --python-exit-code 2 --python blender_import.py -- IN.glb OUT.json
# (Blender 3.4 from Debian). Lists the armatures (bone count), the meshes (vertex count, vertex
# groups, the armature their modifier binds) and the actions (frame range, curve count).
import json
import sys

import bpy
import numpy

# Debian's Blender 3.4 glTF importer still says np.bool, which NumPy 1.24 removed (it reads
# smooth-shading flags with it): give the alias back, as NumPy had it.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

args = sys.argv[sys.argv.index("--") + 1:]
source, report = args[0], args[1]
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj, do_unlink=True)
bpy.ops.import_scene.gltf(filepath=source)

out = {"armatures": [], "meshes": [], "actions": []}
for obj in bpy.data.objects:
    if obj.type == "ARMATURE":
        out["armatures"].append({"name": obj.name, "bones": len(obj.data.bones)})
    elif obj.type == "MESH":
        bound = [m.object.name for m in obj.modifiers if m.type == "ARMATURE" and m.object]
        out["meshes"].append({"name": obj.name, "vertices": len(obj.data.vertices),
                              "vertex_groups": len(obj.vertex_groups), "armature": bound[0] if bound else None,
                              "materials": [m.name for m in obj.data.materials if m]})
for action in bpy.data.actions:
    start, end = action.frame_range
    out["actions"].append({"name": action.name, "start": start, "end": end, "curves": len(action.fcurves)})
with open(report, "w") as f:
    json.dump(out, f)
