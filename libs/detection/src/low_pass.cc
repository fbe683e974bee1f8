// The detector's low-pass from the dsp design: a 2nd-order Butterworth is one section.
#include "tentacle/detection/low_pass.h"

#include "tentacle/dsp/filter_design.h"

namespace tentacle::detection {

ButterworthLowPass::ButterworthLowPass(double cutoff_hz, double sample_rate_hz)
    : section_(
          dsp::DesignButterworthLowPass(2, cutoff_hz, sample_rate_hz).section(0).coefficients()) {}

}  // namespace tentacle::detection
