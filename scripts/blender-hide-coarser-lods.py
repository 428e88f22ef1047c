"""Show one tree after importing a Sylva glTF into Blender: the coarser levels of detail
(objects named NAME_LOD1, NAME_LOD2…, and their primitives' objects) move into a collection
"Sylva coarser LODs" that is excluded from the view layer, so only NAME_LOD0 shows and renders.

Blender's glTF importer (3.4, checked in its source: every node of the file becomes a visible
object, in the scene or not) reads nothing in a file that hides a node, so a Sylva file with
levels of detail (the default MSFT_lod chain, or --lod-layout nodes) imports as every level on
top of each other. Run this once after the import:

- in Blender: Scripting workspace > Open this file > Run Script;
- headless: blender -b FILE.blend --python scripts/blender-hide-coarser-lods.py
  (scripts/blender-import.py --finest-only runs it after each import).

The levels stay in the file (tick the collection in the outliner to see them) and nothing else
is touched. Running it twice changes nothing.
"""

import re

import bpy

COLLECTION = "Sylva coarser LODs"
LEVEL = re.compile(r"_LOD(\d+)(\.\d+)?$")


def level_of(obj):
    """(plant name, level) of the level of detail an object belongs to (its own name or its
    nearest named parent's), or None."""
    while obj is not None:
        m = LEVEL.search(obj.name)
        if m:
            return obj.name[: m.start()], int(m.group(1))
        obj = obj.parent
    return None


def hide_coarser_levels(scene=None):
    """Moves every object of level 1 or coarser of a plant whose level 0 is in the scene into the
    excluded collection (a lone level, one file of --lod-layout files, stays); returns how many
    moved."""
    scene = scene or bpy.context.scene
    levels = {o: level_of(o) for o in scene.objects}
    finest = {lv[0] for lv in levels.values() if lv and lv[1] == 0}
    coarser = [o for o, lv in levels.items() if lv and lv[1] >= 1 and lv[0] in finest]
    if not coarser:
        return 0
    collection = bpy.data.collections.get(COLLECTION)
    if collection is None:
        collection = bpy.data.collections.new(COLLECTION)
    if collection.name not in scene.collection.children:
        scene.collection.children.link(collection)
    for obj in coarser:
        for owner in list(obj.users_collection):
            if owner != collection:
                owner.objects.unlink(obj)
        if obj.name not in collection.objects:
            collection.objects.link(obj)
    for view_layer in scene.view_layers:
        layer = view_layer.layer_collection.children.get(collection.name)
        if layer is not None:
            layer.exclude = True
    return len(coarser)


if __name__ == "__main__":
    moved = hide_coarser_levels()
    print(f"Sylva: {moved} objects of coarser levels of detail moved to the hidden collection '{COLLECTION}'")
