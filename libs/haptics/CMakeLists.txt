# (filled in by the haptics library work)
