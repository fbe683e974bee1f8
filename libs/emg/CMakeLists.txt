# (filled in by the emg library work)
