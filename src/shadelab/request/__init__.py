"""What a render asks for: the flags that make its Scene (flags) and the known failure modes that
Scene falls into, found before rendering (warnings)."""
