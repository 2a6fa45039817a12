"""The neuro-module: neurons, synapses, validation, and the ``ens3.neuromodule/1`` JSON format.

A neuro-module is the unit everything else passes around: ENS³ breeds them, Hinton executes them,
export writes them for robots. The neuron model is SPEC §2 (additive tanh neurons in discrete
time, optional decay); this module only describes the structure and refuses structures the model
does not allow (synapses into inputs, biases on inputs …), naming the offending entry.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any, Literal

from ens3.errors import NetworkError
from ens3.files import read_json, write_text

FORMAT = "ens3.neuromodule/1"
TRANSFERS = ("tanh",)
ROLES = ("input", "hidden", "output")

Role = Literal["input", "hidden", "output"]

_NEURON_KEYS = {"id", "role", "bias", "decay", "label", "fixed"}
_SYNAPSE_KEYS = {"source", "target", "weight", "fixed"}
_TOP_KEYS = {"format", "name", "transfer", "neurons", "synapses", "meta"}


@dataclass(frozen=True)
class Neuron:
    """One neuron. ``fixed`` freezes it against mutation (ISEE's process mode STATIC)."""

    id: int
    role: Role
    bias: float = 0.0
    decay: float = 0.0
    label: str | None = None
    fixed: bool = False


@dataclass(frozen=True)
class Synapse:
    """A weighted connection ``source → target``; ``fixed`` freezes it against mutation."""

    source: int
    target: int
    weight: float
    fixed: bool = False


@dataclass(frozen=True)
class NeuroModule:
    """A recurrent network of tanh neurons, validated on construction.

    The order of ``neurons`` is the network's neuron order everywhere (trace columns, exports);
    input neurons in that order are inputs 0…k−1, output neurons are outputs 0…m−1.
    """

    neurons: tuple[Neuron, ...]
    synapses: tuple[Synapse, ...] = ()
    name: str = ""
    transfer: str = "tanh"
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "neurons", tuple(self.neurons))
        object.__setattr__(self, "synapses", tuple(self.synapses))
        object.__setattr__(self, "meta", dict(self.meta))
        _validate(self)

    # --- structure ---------------------------------------------------------------------------

    def _role_neurons(self, role: str) -> tuple[Neuron, ...]:
        return tuple(n for n in self.neurons if n.role == role)

    @property
    def inputs(self) -> tuple[Neuron, ...]:
        return self._role_neurons("input")

    @property
    def outputs(self) -> tuple[Neuron, ...]:
        return self._role_neurons("output")

    @property
    def hidden(self) -> tuple[Neuron, ...]:
        return self._role_neurons("hidden")

    @property
    def n_inputs(self) -> int:
        return len(self.inputs)

    @property
    def n_outputs(self) -> int:
        return len(self.outputs)

    @property
    def n_neurons(self) -> int:
        return len(self.neurons)

    def index_of(self, neuron_id: int) -> int:
        """Position of the neuron with id ``neuron_id`` in the neuron order."""
        for index, neuron in enumerate(self.neurons):
            if neuron.id == neuron_id:
                return index
        raise NetworkError(f"network {self.name!r} has no neuron with id {neuron_id}")

    def labels(self) -> list[str]:
        """A display name per neuron: its label, or role and id (``hidden 4``)."""
        return [n.label or f"{n.role} {n.id}" for n in self.neurons]

    def with_(self, **changes: Any) -> NeuroModule:
        """A validated copy with some fields replaced (``neurons=…``, ``synapses=…``, ``name=…``)."""
        return replace(self, **changes)

    # --- JSON --------------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        """The ``ens3.neuromodule/1`` document; defaults (bias 0, not fixed …) are left out."""
        neurons = []
        for n in self.neurons:
            entry: dict[str, Any] = {"id": n.id, "role": n.role}
            if n.label is not None:
                entry["label"] = n.label
            if n.bias != 0.0:
                entry["bias"] = n.bias
            if n.decay != 0.0:
                entry["decay"] = n.decay
            if n.fixed:
                entry["fixed"] = True
            neurons.append(entry)
        synapses = []
        for s in self.synapses:
            entry = {"source": s.source, "target": s.target, "weight": s.weight}
            if s.fixed:
                entry["fixed"] = True
            synapses.append(entry)
        return {
            "format": FORMAT,
            "name": self.name,
            "transfer": self.transfer,
            "neurons": neurons,
            "synapses": synapses,
            "meta": dict(self.meta),
        }

    @classmethod
    def from_dict(cls, document: Any, *, source: str = "network") -> NeuroModule:
        """Build a module from an ``ens3.neuromodule/1`` document, refusing anything invalid.

        ``source`` (usually the file name) starts every error message.
        """
        try:
            return _parse(document)
        except NetworkError as exc:
            raise NetworkError(f"{source}: {exc}") from None

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> NeuroModule:
        """Read an ``ens3.neuromodule/1`` JSON file."""
        return cls.from_dict(read_json(path, "network file", NetworkError), source=str(path))

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the module as ``ens3.neuromodule/1`` JSON, atomically (:mod:`ens3.files`)."""
        write_text(path, json.dumps(self.to_dict(), indent=2, allow_nan=False) + "\n")


def empty(n_inputs: int, n_outputs: int, name: str = "") -> NeuroModule:
    """The empty network ENS³ starts from: inputs and outputs, no hidden neurons, no synapses."""
    neurons = [Neuron(i, "input", label=f"I{i + 1}") for i in range(n_inputs)]
    neurons += [Neuron(n_inputs + k, "output", label=f"O{k + 1}") for k in range(n_outputs)]
    return NeuroModule(tuple(neurons), (), name=name)


# --- parsing and validation ----------------------------------------------------------------------


def _parse(document: Any) -> NeuroModule:
    if not isinstance(document, dict):
        raise NetworkError(f'expected a JSON object with "format": "{FORMAT}", got {type(document).__name__}')
    fmt = document.get("format")
    if fmt != FORMAT:
        raise NetworkError(f'unknown format {fmt!r}; expected "format": "{FORMAT}"')
    _refuse_unknown_keys(document, _TOP_KEYS, "the document")
    name = document.get("name", "")
    if not isinstance(name, str):
        raise NetworkError(f'"name" must be a string, got {name!r}')
    transfer = document.get("transfer", "tanh")
    meta = document.get("meta", {})
    if not isinstance(meta, dict):
        raise NetworkError(f'"meta" must be an object, got {meta!r}')
    neurons = tuple(_parse_neuron(entry, k) for k, entry in enumerate(_list(document, "neurons")))
    synapses = tuple(_parse_synapse(entry, k) for k, entry in enumerate(_list(document, "synapses")))
    return NeuroModule(neurons, synapses, name=name, transfer=transfer, meta=meta)


def _list(document: dict[str, Any], key: str) -> list[Any]:
    value = document.get(key, [])
    if not isinstance(value, list):
        raise NetworkError(f'"{key}" must be a list, got {type(value).__name__}')
    return value


def _refuse_unknown_keys(entry: dict[str, Any], known: set[str], where: str) -> None:
    unknown = sorted(set(entry) - known)
    if unknown:
        raise NetworkError(
            f"{where} has unknown key(s) {', '.join(map(repr, unknown))}; known: {', '.join(sorted(known))}"
        )


def _parse_neuron(entry: Any, k: int) -> Neuron:
    where = f"neuron #{k}"
    if not isinstance(entry, dict):
        raise NetworkError(f"{where} must be an object, got {entry!r}")
    _refuse_unknown_keys(entry, _NEURON_KEYS, where)
    for key in ("id", "role"):
        if key not in entry:
            raise NetworkError(f'{where} has no "{key}"')
    return Neuron(
        id=_int(entry["id"], f'{where}: "id"'),
        role=entry["role"],
        bias=_number(entry.get("bias", 0.0), f'{where}: "bias"'),
        decay=_number(entry.get("decay", 0.0), f'{where}: "decay"'),
        label=entry.get("label"),
        fixed=_bool(entry.get("fixed", False), f'{where}: "fixed"'),
    )


def _parse_synapse(entry: Any, k: int) -> Synapse:
    where = f"synapse #{k}"
    if not isinstance(entry, dict):
        raise NetworkError(f"{where} must be an object, got {entry!r}")
    _refuse_unknown_keys(entry, _SYNAPSE_KEYS, where)
    for key in ("source", "target", "weight"):
        if key not in entry:
            raise NetworkError(f'{where} has no "{key}"')
    return Synapse(
        source=_int(entry["source"], f'{where}: "source"'),
        target=_int(entry["target"], f'{where}: "target"'),
        weight=_number(entry["weight"], f'{where}: "weight"'),
        fixed=_bool(entry.get("fixed", False), f'{where}: "fixed"'),
    )


def _int(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise NetworkError(f"{where} must be an integer, got {value!r}")
    return value


def _number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise NetworkError(f"{where} must be a number, got {value!r}")
    try:
        return float(value)
    except OverflowError:  # an integer beyond any double
        raise NetworkError(f"{where} must be a finite number, got an integer of {len(str(value))} digits") from None


def _bool(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise NetworkError(f"{where} must be true or false, got {value!r}")
    return value


def _validate(module: NeuroModule) -> None:
    """Refuse what the neuron model does not allow, naming the entry (SPEC §2–3)."""
    if module.transfer not in TRANSFERS:
        raise NetworkError(f"unknown transfer function {module.transfer!r}; supported: {', '.join(TRANSFERS)}")
    if not module.neurons:
        raise NetworkError("the network has no neurons; it needs at least one input or output neuron")
    roles: dict[int, str] = {}
    for k, n in enumerate(module.neurons):
        where = f"neuron #{k} (id {n.id})"
        if isinstance(n.id, bool) or not isinstance(n.id, int) or n.id < 0:
            raise NetworkError(f"neuron #{k}: id must be a non-negative integer, got {n.id!r}")
        if n.id in roles:
            raise NetworkError(f"{where}: duplicate neuron id {n.id}")
        if n.role not in ROLES:
            raise NetworkError(f"{where}: unknown role {n.role!r}; use one of {', '.join(ROLES)}")
        if n.label is not None and not isinstance(n.label, str):
            raise NetworkError(f"{where}: label must be a string, got {n.label!r}")
        for key, value in (("bias", n.bias), ("decay", n.decay)):
            if not _finite(value):
                raise NetworkError(f"{where}: {key} must be a finite number, got {value!r}")
        if n.role == "input" and n.bias != 0.0:
            raise NetworkError(f"{where}: bias on an input neuron; input neurons are buffers and take no bias")
        if n.role == "input" and n.decay != 0.0:
            raise NetworkError(f"{where}: decay on an input neuron; input neurons are buffers and have no state")
        if not 0.0 <= n.decay <= 1.0:
            raise NetworkError(f"{where}: decay must lie in [0, 1], got {n.decay!r}")
        roles[n.id] = n.role
    seen: set[tuple[int, int]] = set()
    for k, s in enumerate(module.synapses):
        where = f"synapse #{k} ({s.source} -> {s.target})"
        for end in ("source", "target"):
            neuron_id = getattr(s, end)
            if neuron_id not in roles:
                raise NetworkError(f"{where}: unknown {end} neuron id {neuron_id!r}")
        if roles[s.target] == "input":
            raise NetworkError(f"{where}: synapse into input neuron {s.target}; input neurons take no synapses")
        if not _finite(s.weight):
            raise NetworkError(f"{where}: weight must be a finite number, got {s.weight!r}")
        if (s.source, s.target) in seen:
            raise NetworkError(f"{where}: duplicate synapse; there is already one from {s.source} to {s.target}")
        seen.add((s.source, s.target))
    rate = module.meta.get("rate_hz")
    if rate is not None and not (_finite(rate) and rate > 0):
        raise NetworkError(
            f"meta: rate_hz (how often the network is updated, Hz) must be a positive number, got {rate!r}"
        )


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
