# (filled in by the detect_tool work)
