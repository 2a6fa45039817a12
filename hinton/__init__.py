"""Hinton — executes neuro-modules (SPEC §2) over signal buffers and against simulators.

``execute(module, inputs)`` gives every neuron's signal, ``execute_population(modules, inputs)``
the outputs of a whole population in one parallel call; ``run(module, simulator, steps)`` drives
any :class:`Simulator` step by step and records a :class:`Trace`.
"""

from hinton.compiled import CompiledNetwork, compile_module, pack, pack_dense
from hinton.executor import Executor, execute, execute_population
from hinton.simulator import Simulator, Trace, run

__all__ = [
    "CompiledNetwork",
    "Executor",
    "Simulator",
    "Trace",
    "compile_module",
    "execute",
    "execute_population",
    "pack",
    "pack_dense",
    "run",
]
