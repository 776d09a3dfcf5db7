# A block of uniformly sampled multichannel data (probes, bearing forces, shaft channels).
std_msgs/Header header      # stamp: sim time of the first sample; frame_id: source node
uint64 sequence             # per topic, starts at 0, +1 per block; a gap means a dropped block
float64 sample_period       # s
string[] channel_names
string[] units              # one per channel, e.g. "um", "N", "rad", "rad/s"
uint32 n_samples
# The samples, sample-major (x[i * len(channel_names) + c]), in exactly one of:
float64[] data              # float64: full precision (the simulator's shaft angles and speeds)
float32[] data32            # float32: 24-bit mantissa, 6e-8 relative (the simulator's probes,
                            # um, and bearing forces, N: on a 100 um orbit the step is 8e-6 um,
                            # far below the probes' 0.05 um RMS noise); half the bytes
