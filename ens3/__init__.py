"""ens3 — evolve and run small recurrent neuro-modules (ENS³, after Manoonpong 2007).

The public surface: :class:`NeuroModule` (with :class:`Neuron`, :class:`Synapse`) and the
user-error family in :mod:`ens3.errors`. Execution lives in :mod:`hinton`, signals in
:mod:`datareader`.
"""

from ens3.errors import Ens3Error
from ens3.neuromodule import FORMAT, Neuron, NeuroModule, Synapse

__version__ = "0.1.0"

__all__ = ["FORMAT", "Ens3Error", "Neuron", "NeuroModule", "Synapse", "__version__"]
