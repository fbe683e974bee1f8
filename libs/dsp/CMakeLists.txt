# (filled in by the dsp library work)
