"""The symbolic V2A engine: pure Python, never imports MuJoCo or torch."""
