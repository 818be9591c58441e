"""Blender's bundled FBX and glTF exporters with the settings a motion needs, on the selected
objects: every frame as it is (no key simplification), only each armature's own action (the
defaults export every action in the file)."""
import bpy


def write_fbx(path, object_types=('ARMATURE',)):
    bpy.ops.export_scene.fbx(filepath=str(path), use_selection=True,
                             object_types=set(object_types), add_leaf_bones=False,
                             bake_anim=True, bake_anim_use_all_actions=False,
                             bake_anim_use_nla_strips=False,
                             bake_anim_force_startend_keying=True, bake_anim_simplify_factor=0.0)


def write_glb(path):
    bpy.ops.export_scene.gltf(filepath=str(path), export_format='GLB', use_selection=True,
                              export_animations=True, export_force_sampling=True,
                              export_animation_mode='ACTIVE_ACTIONS')
