"""Add Body: the procedural mannequin (core.body) as a Blender mesh skinned to an SMPL armature.

The geometry comes from the armature's own rest pose (any height, any SMPL spelling, Y-up rigs
included): one mesh object, smooth shaded, a vertex group per bone, an Armature modifier, and
three materials so the character's left (blue) and right (orange) read at a glance.
"""
import bpy
import numpy as np

from ..core import quat as Q
from ..core.body import SIDES, body_mesh
from ..core.skeleton import JOINTS
from .armature import rest_frames, rest_offsets, smpl_bone_map

# Viewport / Workbench colours (RGBA): centre grey, the character's left blue, right orange.
COLOURS = {"centre": (0.78, 0.77, 0.74, 1.0), "left": (0.22, 0.45, 0.92, 1.0),
           "right": (0.95, 0.5, 0.13, 1.0)}


def material(name, colour):
    """A material named `name` with this viewport colour (reused if it exists)."""
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    mat.diffuse_color = colour
    return mat


def add_body(context, armature, name="Body"):
    """A new mannequin mesh object parented to `armature` and deformed by it; returns it."""
    bone_map = smpl_bone_map(armature)
    C, _, heads, _ = rest_frames(armature, bone_map)
    body = body_mesh(rest_offsets(heads))
    verts = Q.rotate(C[None], body.vertices)            # contract axes -> armature axes
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts.tolist(), [], body.faces.tolist())
    mesh.polygons.foreach_set("material_index", body.face_side.astype(np.int32))
    mesh.polygons.foreach_set("use_smooth", np.ones(len(body.faces), dtype=bool))
    mesh.update()
    for side in SIDES:
        mesh.materials.append(material(f"body_{side}", COLOURS[side]))
    obj = bpy.data.objects.new(name, mesh)
    context.collection.objects.link(obj)
    for joint in JOINTS:
        group = obj.vertex_groups.new(name=bone_map[joint])
        index, weight = body.weights[joint]
        for i, w in zip(index.tolist(), weight.tolist()):
            group.add([i], w, 'REPLACE')
    obj.parent = armature
    obj.matrix_parent_inverse.identity()
    mod = obj.modifiers.new("Armature", 'ARMATURE')
    mod.object = armature
    return obj
