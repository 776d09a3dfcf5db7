# One order-tracked harmonic u(t) = A cos(n*Psi(t) + phi) of one channel.
# quality is a bit set of the QUALITY_* flags below (0 = QUALITY_OK).
uint8 QUALITY_OK=0
uint8 QUALITY_ORDERS_TOO_CLOSE=1   # another tracked order is within the filter bandwidth
uint8 QUALITY_LOW_SNR=2            # amplitude not clearly above the noise floor
uint8 QUALITY_SETTLING=4           # filter has not yet settled after start or a gap
uint8 QUALITY_DROPPED_INPUT=8      # input blocks were dropped inside the filter window

string channel              # input channel name, e.g. "S1_x"
string order                # "1xLP", "1xHP", "2xLP" or "2xHP"
float64 speed_rpm           # r/min, speed of the shaft the order refers to
float64 frequency_hz        # Hz, order frequency n * speed / 60
float64 amplitude_0pk       # A, 0-pk, in unit
float64 amplitude_pkpk      # 2A, pk-pk, in unit
string unit                 # unit of the amplitudes, e.g. "um", "N"
float64 phase_lag_deg       # Bently phase lag, 0..360 deg: (-phi) mod 360
float64 math_phase_deg      # math phase phi, -180..180 deg
uint8 quality               # bit set of QUALITY_* flags
float64 error_bound_pct     # %, the estimator's own close-order error bound: relative complex
                            # error of this estimate from other orders near its frequency, in
                            # percent of the amplitude (phase bound = asin(bound)); NaN where not
                            # computed (at the noise floor, or a bag recorded before this field)
