# A block of uniformly sampled multichannel data (probes, bearing forces, shaft channels).
std_msgs/Header header      # stamp: sim time of the first sample; frame_id: source node
uint64 sequence             # per topic, starts at 0, +1 per block; a gap means a dropped block
float64 sample_period       # s
string[] channel_names
string[] units              # one per channel, e.g. "um", "N", "rad", "rad/s"
uint32 n_samples
# The samples, sample-major (x[i * len(channel_names) + c]), in exactly one of:
float64[] data              # float64: full precision
float32[] data32            # float32: 24-bit mantissa, 6e-8 relative (the simulator's probes,
                            # um, and bearing forces, N: on a 100 um orbit the step is 8e-6 um,
                            # far below the probes' 0.05 um RMS noise); half the bytes
# With the samples in data32, data is empty or holds a straight line per channel that data32
# is relative to, origin[0..C-1] then step per sample[0..C-1] (C = len(channel_names)):
#   x[i, c] = data32[i * C + c] + data[c] + data[C + c] * i
# The simulator's shaft block (angles to thousands of rad, speeds) is sent so, the line
# through each channel's first and last sample of the block: float32 then keeps 6e-8 of
# the distance from the line, a T^2 / 8 at an acceleration a over a block of T s (the
# default run-up's angles: < 1e-9 rad), where float32 of the angles themselves would
# keep only ~1e-4 rad.
