"""Import glTF files into Blender and time it: one JSON line per file on stdout.

Usage: blender -b --factory-startup --python scripts/blender-import.py -- [--finest-only] FILE.glb...

Each file is imported into an empty scene with Blender's own glTF importer (defaults); the
line gives the import's wall-clock seconds, the mesh objects and their triangles, the triangles
of the objects that show (visible in the viewport: what a user sees) and the largest
|coordinate| of any vertex in world space (a misplaced quantised file shows there).
With --finest-only, scripts/blender-hide-coarser-lods.py runs after each import (the levels
of detail but the finest move to an excluded collection) and the line says how many moved.
"""

import json
import sys
import time

import numpy

# Blender 3.4's importer still uses numpy.bool, which numpy 1.24 removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy  # noqa: E402 (after the numpy shim)

args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
finest_only = "--finest-only" in args
files = [a for a in args if a != "--finest-only"]
hide = None
if finest_only:
    import os
    import runpy

    here = os.path.dirname(os.path.abspath(__file__))
    hide = runpy.run_path(os.path.join(here, "blender-hide-coarser-lods.py"))["hide_coarser_levels"]
if not files:
    sys.stderr.write("usage: blender -b --python scripts/blender-import.py -- FILE.glb...\n")
    sys.exit(2)
for path in files:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    t0 = time.perf_counter()
    bpy.ops.import_scene.gltf(filepath=path)
    secs = time.perf_counter() - t0
    moved = hide() if hide else None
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
                "visible_triangles": sum(n for name, n in triangles.items() if bpy.data.objects[name].visible_get()),
                "hidden_objects_moved": moved,
                "max_abs_coordinate_m": extent,
            }
        ),
        flush=True,
    )
