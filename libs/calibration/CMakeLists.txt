# (filled in by the calibration library work)
