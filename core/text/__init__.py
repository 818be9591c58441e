"""Text: decomposition into parts and periods, kinematic descriptions, captions, encoder."""
