# (filled in by the detection library work)
