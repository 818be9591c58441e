"""Generation core: pure Python + numpy (+ onnxruntime, tokenizers). Never imports bpy.

Keep this file light: submodules are imported where they are used, so `import core` is fast
inside Blender.
"""
__version__ = "0.1.0"
