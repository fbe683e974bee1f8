# (filled in by the emg_tool work)
