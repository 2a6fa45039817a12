"""ens3 — evolve and run small recurrent neuro-modules (ENS³, after Manoonpong 2007).

The public surface: :class:`NeuroModule` (with :class:`Neuron`, :class:`Synapse`), the run loop
:class:`Evolution` (imported on first use: it pulls in numba) and the user-error family in
:mod:`ens3.errors`. Execution lives in :mod:`hinton`, signals in :mod:`datareader`.
"""

from typing import TYPE_CHECKING

from ens3._version import __version__
from ens3.errors import Ens3Error
from ens3.neuromodule import FORMAT, NeuroModule, Neuron, Synapse

if TYPE_CHECKING:
    from ens3.evolution import Evolution

__all__ = ["FORMAT", "Ens3Error", "Evolution", "NeuroModule", "Neuron", "Synapse", "__version__"]


def __getattr__(name: str) -> "type[Evolution]":
    if name == "Evolution":
        from ens3.evolution import Evolution

        return Evolution
    raise AttributeError(f"module 'ens3' has no attribute {name!r}")
