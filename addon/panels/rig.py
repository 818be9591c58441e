"""Apply to Rig and Export panels (filled in by the rig issue)."""
CLASSES = ()
