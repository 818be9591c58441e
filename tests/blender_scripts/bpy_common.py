"""What every bpy check script here does the same way. They run as `python SCRIPT.py ...`, so
this folder is on sys.path and `from bpy_common import ...` finds this file."""
import bpy

MODULE = "bl_ext.user_default.text2motion"


def call(op, *args, **kw):
    """(result set or 'RuntimeError', message): an ERROR report raises RuntimeError in a script."""
    try:
        return sorted(op(*args, **kw)), ""
    except RuntimeError as e:
        return "RuntimeError", str(e).strip()


def install(zip_path):
    """Install the extension zip into the user repository and enable it; True when enabled."""
    bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default",
                                             enable_on_install=True)
    return bpy.context.preferences.addons.get(MODULE) is not None
