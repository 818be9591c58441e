"""Add-on preferences: sampler threads, an alternative model folder, and the optional LLM
endpoint for decomposition (off by default; used only when enabled here and Blender allows
online access)."""
import bpy
from bpy.props import BoolProperty, IntProperty, StringProperty

# The extension's package (bl_ext.REPO.text2motion): the key of its preferences.
PACKAGE = __package__.rpartition(".")[0]


class MotionPreferences(bpy.types.AddonPreferences):
    bl_idname = PACKAGE

    threads: IntProperty(name="Threads", default=2, min=1, max=64,
                         description="CPU threads the generator uses")
    model_folder: StringProperty(name="Model Folder", subtype='DIR_PATH', default="",
                                 description="A folder with generator.onnx and config.json; "
                                             "empty: the model shipped with the extension")
    use_llm: BoolProperty(name="Decompose with an LLM", default=False,
                          description="Send the prompt to the LLM server below to split it into "
                                      "body parts (needs Allow Online Access)")
    llm_url: StringProperty(name="LLM Server", default="http://127.0.0.1:8080",
                            description="An OpenAI-compatible chat server (llama.cpp, Ollama, "
                                        "vLLM)")

    def draw(self, context):
        col = self.layout.column()
        col.prop(self, "threads")
        col.prop(self, "model_folder")
        col.separator()
        col.prop(self, "use_llm")
        row = col.row()
        row.enabled = self.use_llm
        row.prop(self, "llm_url")
        if self.use_llm:
            col.label(text=llm_status(self), icon='INFO')


def get(context=None):
    """The preferences, or None when the add-on is loaded outside the extension system."""
    context = context or bpy.context
    addon = context.preferences.addons.get(PACKAGE)
    return addon.preferences if addon is not None else None


def llm_url(context=None):
    """The LLM address to use, or None: only when enabled and online access is allowed."""
    prefs = get(context)
    if prefs is None or not prefs.use_llm or not prefs.llm_url.strip():
        return None
    if not getattr(bpy.app, "online_access", True):
        return None
    return prefs.llm_url.strip()


def llm_status(prefs):
    if not getattr(bpy.app, "online_access", True):
        return "Blender's Allow Online Access is off: decomposition stays offline"
    return f"prompts are sent to {prefs.llm_url.strip()}"


CLASSES = (MotionPreferences,)
