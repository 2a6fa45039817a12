"""Data Reader: buffers of sensor data plus target data that a network is run against, sample by sample.

A :class:`SignalBuffer` holds inputs (T, n), optional targets and per-sample labels at a sample rate (the network's
update rate). ``load``/``save`` read and write .npy, .csv, .wav and .h5 files; ``map_to_unit``, ``resample``,
``quantize``, ``concatenate`` and ``mix`` prepare buffers; ``datareader.synth`` synthesises documented stand-ins
for the book's recordings (tones, sweeps, motor noise, whisker bursts, stereo pairs).
"""

from datareader import synth
from datareader.buffer import SignalBuffer
from datareader.io import load, save
from datareader.transform import concatenate, map_to_unit, mix, quantize, resample

__all__ = ["SignalBuffer", "concatenate", "load", "map_to_unit", "mix", "quantize", "resample", "save", "synth"]
