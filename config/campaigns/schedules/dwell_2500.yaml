# A dwell at LP 2500 r/min, HP locked at 1.5 x LP, for the fault dataset campaign
# (config/campaigns/fault_dataset.yaml): 8 s at a steady speed, long enough for the
# order tracker to settle and for sub- and super-harmonics to be resolved.
description: Dwell at LP 2500 r/min for 8 s, HP locked at 1.5 x LP
lp:
  start: 2500                # r/min
  segments:
    - kind: hold
      duration: 8          # s
hp:
  ratio: 1.5
