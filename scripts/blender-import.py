"""Import glTF files into Blender and time it: one JSON line per file on stdout.

Usage: blender -b --factory-startup --python scripts/blender-import.py -- FILE.glb...

Each file is imported into an empty scene with Blender's own glTF importer (defaults); the
line gives the import's wall-clock seconds, the mesh objects and their triangles, and the
largest |coordinate| of any vertex in world space (a misplaced quantised file shows there).
"""

import json
import sys
import time

import numpy

# Blender 3.4's importer still uses numpy.bool, which numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy  # noqa: E402 (after the numpy shim)

files = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
if not files:
    sys.stderr.write("usage: blender -b --python scripts/blender-import.py -- FILE.glb...\n")
    sys.exit(2)
for path in files:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    t0 = time.perf_counter()
    bpy.ops.import_scene.gltf(filepath=path)
    secs = time.perf_counter() - t0
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    triangles = {}
    extent = 0.0
    for o in meshes:
        triangles[o.name] = sum(len(p.vertices) - 2 for p in o.data.polygons)
        for corner in o.bound_box:
            world = o.matrix_world @ __import__("mathutils").Vector(corner)
            extent = max(extent, max(abs(c) for c in world))
    print(
        json.dumps(
            {
                "file": path,
                "import_secs": secs,
                "triangles": triangles,
                "total_triangles": sum(triangles.values()),
                "max_abs_coordinate_m": extent,
            }
        ),
        flush=True,
    )
