"""The arithmetic of one network step, in the exact order of Hinton's kernels, for the code generators.

Hinton computes every non-input neuron i as ``a = κ_i·a_i(t−1)``, then ``a += w·o_j(t−1)`` for its
synapses by ascending source position, then ``a += b_i``, and ``o_i = tanh(a)`` for all of them at
once (SPEC §2). The generated C and Python repeat these operations one for one, so that they agree
with ``hinton.execute`` to the last bit; a term that is an exact zero (κ = 0, b = 0) is left out, which
changes no value (x + 0 = x; only the sign of an exact zero could differ).
"""

from __future__ import annotations

import keyword
import re
from dataclasses import dataclass

from ens3.errors import Ens3Error
from ens3.neuromodule import NeuroModule

_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*\Z")  # no leading "_": C reserves those names at file scope


@dataclass(frozen=True)
class Unit:
    """One computing neuron: its position, decay, incoming (source position, weight) and bias."""

    position: int
    decay: float
    terms: tuple[tuple[int, float], ...]
    bias: float


@dataclass(frozen=True)
class Plan:
    n_neurons: int
    inputs: tuple[int, ...]  # positions of input neurons, in input order
    outputs: tuple[int, ...]  # positions of output neurons, in output order
    units: tuple[Unit, ...]  # computing neurons in neuron order
    captions: tuple[str, ...]  # "I1 (input, id 0)" per position


def plan(module: NeuroModule) -> Plan:
    position = {n.id: k for k, n in enumerate(module.neurons)}
    incoming: dict[int, list[tuple[int, float]]] = {k: [] for k in range(module.n_neurons)}
    for s in module.synapses:
        incoming[position[s.target]].append((position[s.source], s.weight))
    units = tuple(
        Unit(k, n.decay, tuple(sorted(incoming[k])), n.bias) for k, n in enumerate(module.neurons) if n.role != "input"
    )
    labels = module.labels()
    return Plan(
        n_neurons=module.n_neurons,
        inputs=tuple(k for k, n in enumerate(module.neurons) if n.role == "input"),
        outputs=tuple(k for k, n in enumerate(module.neurons) if n.role == "output"),
        units=units,
        captions=tuple(f"{code_comment(labels[k])} ({n.role}, id {n.id})" for k, n in enumerate(module.neurons)),
    )


def tanh_constants() -> dict[str, str]:
    """The constants of Hinton's transfer function (``hinton._kernels.tanh``) as exact literals.

    The generators repeat that function operation for operation (the Cody–Waite/Padé form with fused
    multiply-adds above |x| = 0.625, Cephes' rational form below); the tests compare against Hinton, so
    a change of the kernel that the port does not follow fails there.
    """
    from hinton import _kernels as k

    names = (
        "P0",
        "P1",
        "P2",
        "Q0",
        "Q1",
        "Q2",
        "EP0",
        "EP1",
        "EP2",
        "EQ0",
        "EQ1",
        "EQ2",
        "EQ3",
        "LN2_HI",
        "LN2_LO",
        "2_OVER_LN2",
        "MAGIC",
        "Z_MAX",
    )
    values = {name: float(getattr(k, f"_{name}")) for name in names}
    values["NEG_LN2_HI"], values["NEG_LN2_LO"] = -values.pop("LN2_HI"), -values.pop("LN2_LO")
    return {name: literal(value) for name, value in values.items()}


def check_prefix(prefix: str) -> str:
    """Refuse a prefix that is not a C (and Python) identifier, or that C reserves (a leading underscore): it
    names the generated functions, types and macros."""
    if not _IDENTIFIER.match(prefix) or keyword.iskeyword(prefix):
        raise Ens3Error(
            f"--prefix {prefix!r}: use a C identifier (letters, digits and underscores, starting with a letter)"
        )
    return prefix


def code_comment(text: str) -> str:
    """Text safe inside a C ``/* … */`` or a Python ``#`` comment: ASCII, one line, and neither ``*/`` (which
    would end the comment, letting a network's name or a label inject code) nor ``/*`` (which GCC's -Wall
    flags inside a comment)."""
    text = text.encode("ascii", "backslashreplace").decode("ascii")
    return " ".join(text.split()).replace("*/", "* /").replace("/*", "/ *")


def literal(value: float) -> str:
    """A double literal that reads back as exactly ``value`` in C and Python."""
    text = repr(float(value))
    return text if any(c in text for c in ".eEn") else text + ".0"
