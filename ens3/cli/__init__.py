"""The ``ens3`` command line (click): ``ens3 evolve``, ``run``, ``sim``, ``export``, ``analyze`` … (``ens3 --help``).

It is the top layer of the project: the only part that knows the engine, the simulator and the book's tasks at once.
"""

from ens3.cli.main import main

__all__ = ["main"]
