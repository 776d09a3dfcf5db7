"""Helpers for the tests and the benchmarks, not used by the rig itself: synthetic
order signals with known amplitudes and phases (`synthetic`), and bags written from a
simulated run with the rig's own writer and message layouts (`sim_bag`: the one way
the tests write a bag of the rig's topics; tests/support/bag_fixtures.py writes small
bags of a few generic messages for the bag format's own tests)."""
