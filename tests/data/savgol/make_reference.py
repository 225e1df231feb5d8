"""Writes the scipy.signal.savgol_filter reference values the Savitzky-Golay tests compare to.

Run once with Debian's python3-scipy (/usr/bin/python3 make_reference.py); the outputs are committed.
"""
import numpy as np
from scipy.signal import savgol_filter

rng = np.random.default_rng(7)
t = np.linspace(0.0, 4.0, 64)
signal = np.sin(2.0 * t) + 0.3 * t + 0.2 * rng.standard_normal(t.size)
np.save("input.npy", signal)
for window, order in [(21, 3), (5, 2), (11, 4), (7, 0), (3, 1)]:
    np.save(f"savgol_w{window}_p{order}.npy", savgol_filter(signal, window, order))
