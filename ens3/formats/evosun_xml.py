"""EvoSun XML, the network format of ISEE (EvoSun, Hinton) that NERD also reads.

A network is ``<Net Transferfunction="tanh" SynapseMode="conventional">`` holding one ``<Neuron Bias
Layer Process [Kappa]>`` per neuron, and inside each neuron the ``<Synapse Source Strength Process>``
elements that end in it. ``Source`` is the position of the source neuron in the file; ISEE keeps its
neurons as inputs, then outputs, then hidden neurons, and numbers them so, so that is the order written
here. ``Process="static"`` is ens3's ``fixed``; ``Kappa`` is the decay κ.

What the format has no place for (ids, labels, the name, ``meta`` and the neuron and synapse order of
the ens3 file) is kept in one XML comment inside ``<Net>``, which ISEE and NERD skip. Reading a file
that carries it gives back exactly the module that was written; a file from ISEE or NERD (no comment)
reads with ids 0…n−1 in file order and labels I1…, O1…, H1….

An ISEE run log ``<Evolution>`` (generations of populations of ``<EvoObject SysPerf …>`` each holding
a ``<Net>``) is read too: :func:`read_evolution` lists its individuals, :func:`load` takes the best.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, overload

from ens3.errors import NetworkError
from ens3.files import write_text
from ens3.formats._xml import (
    FormatError,
    Node,
    attr,
    comment_text,
    fmt_float,
    integer,
    number,
    parse,
    read_bytes,
    required,
    where,
)
from ens3.neuromodule import FORMAT, NeuroModule, Neuron, Synapse

NAME = "evosun-xml"
_LAYERS = {"input": "input", "output": "output", "hidden": "hidden"}
_ROLE_RANK = {"input": 0, "output": 1, "hidden": 2}
_PROCESS_FIXED = {"static": True, "consistent": False, "dynamic": False}
_COMMENT_TAG = FORMAT  # the comment that keeps what EvoSun XML cannot hold starts with this

# The grammar of the elements and attributes written here (a subset of what ISEE declares, plus
# Kappa, which ISEE writes but leaves out of its grammar), so that ISEE's validating parser is content.
_DOCTYPE = """<!DOCTYPE Net [
  <!ELEMENT Net (Neuron+)>
  <!ATTLIST Net Transferfunction CDATA #REQUIRED SynapseMode CDATA #REQUIRED>
  <!ELEMENT Neuron (Synapse*)>
  <!ATTLIST Neuron Bias CDATA #REQUIRED Kappa CDATA #IMPLIED Layer CDATA #REQUIRED Process CDATA #REQUIRED>
  <!ELEMENT Synapse EMPTY>
  <!ATTLIST Synapse Source CDATA #REQUIRED Strength CDATA #REQUIRED Process CDATA #REQUIRED>
]>"""


# --- writing -------------------------------------------------------------------------------------


def isee_order(module: NeuroModule) -> list[int]:
    """Positions of the module's neurons in ISEE's order: inputs, outputs, hidden (each in file order)."""
    return sorted(range(module.n_neurons), key=lambda k: (_ROLE_RANK[module.neurons[k].role], k))


def to_xml(module: NeuroModule) -> str:
    """The module as an EvoSun ``<Net>`` document (text)."""
    order = isee_order(module)
    position = {module.neurons[k].id: p for p, k in enumerate(order)}
    keep = {
        "name": module.name,
        "meta": module.meta,
        "neurons": [[module.neurons[k].id, module.neurons[k].label] for k in order],
        "order": [position[n.id] for n in module.neurons],
        "synapses": [[position[s.source], position[s.target]] for s in module.synapses],
    }
    blob = comment_text(json.dumps(keep, ensure_ascii=True, allow_nan=False, separators=(",", ":")))
    incoming: dict[int, list[Synapse]] = {n.id: [] for n in module.neurons}
    for s in module.synapses:
        incoming[s.target].append(s)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', _DOCTYPE]
    lines.append(f"<Net{attr('Transferfunction', 'tanh')}{attr('SynapseMode', 'conventional')}>")
    lines.append(f"  <!-- {_COMMENT_TAG} {blob} -->")
    for k in order:
        n = module.neurons[k]
        kappa = attr("Kappa", fmt_float(n.decay)) if n.decay != 0.0 else ""
        lines.append(
            f"  <Neuron{attr('Bias', fmt_float(n.bias))}{kappa}{attr('Layer', n.role)}"
            f"{attr('Process', _process(n.fixed))}>"
        )
        for s in sorted(incoming[n.id], key=lambda s: position[s.source]):
            lines.append(
                f"    <Synapse{attr('Source', position[s.source])}{attr('Strength', fmt_float(s.weight))}"
                f"{attr('Process', _process(s.fixed))}/>"
            )
        # never an empty element: ISEE's reader walks the children of every <Neuron> and needs one
        lines.append("  </Neuron>")
    lines.append("</Net>")
    return "\n".join(lines) + "\n"


def write(module: NeuroModule, path: str | os.PathLike[str]) -> list[Path]:
    """Write the module as EvoSun XML; returns the files written."""
    path = Path(path)
    write_text(path, to_xml(module))
    return [path]


def _process(fixed: bool) -> str:
    return "static" if fixed else "dynamic"


# --- reading -------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Individual:
    """One ``<EvoObject>`` of an ISEE ``<Evolution>`` file."""

    generation: int
    population: str
    index: int
    system_fitness: float
    raw_fitness: float
    age: int | None
    pin: int | None
    parent_pin: int | None
    module: NeuroModule


def load(path: str | os.PathLike[str], individual: str = "best") -> NeuroModule:
    """A network from an EvoSun file: the ``<Net>`` itself, or an individual of an ``<Evolution>`` run.

    ``individual`` chooses within an ``<Evolution>``: ``best`` (the highest SysPerf in the whole file;
    the first such on ties), ``rank:K`` (the K-th best of the last generation) or ``id:N`` (ISEE's
    PIN N, its latest appearance).
    """
    path = Path(path)
    root = parse(read_bytes(path, "EvoSun XML"), str(path))
    if root.tag == "Net":
        if individual != "best":
            raise FormatError(f"{path}: --individual {individual} needs an ISEE <Evolution> file; this is one <Net>")
        return from_node(root, str(path), default_name=path.stem)
    if root.tag == "Evolution":
        return _choose(_individuals(root, str(path), path.stem), individual, str(path))
    raise FormatError(
        f"{where(str(path), root)} is not EvoSun XML; expected a <Net> network or an ISEE <Evolution> run"
    )


def read_evolution(path: str | os.PathLike[str]) -> list[Individual]:
    """Every individual of an ISEE ``<Evolution>`` file, in file order."""
    path = Path(path)
    root = parse(read_bytes(path, "EvoSun XML"), str(path))
    if root.tag != "Evolution":
        raise FormatError(f"{where(str(path), root)}: expected an ISEE <Evolution> run")
    return _individuals(root, str(path), path.stem)


def from_text(text: str | bytes, source: str = "network", default_name: str = "") -> NeuroModule:
    """A network from the text of an EvoSun ``<Net>`` document."""
    root = parse(text, source)
    if root.tag != "Net":
        raise FormatError(f"{where(source, root)}: expected <Net>")
    return from_node(root, source, default_name)


def from_node(net: Node, source: str, default_name: str = "") -> NeuroModule:
    """Build a module from a ``<Net>`` element, refusing what ens3 cannot run."""
    transfer = required(source, net, "Transferfunction")
    if transfer != "tanh":
        raise FormatError(
            f"{where(source, net)}: Transferfunction={transfer!r}; ens3 runs tanh networks only (SPEC §2)"
        )
    mode = net.attrib.get("SynapseMode", "conventional")
    if mode != "conventional":
        raise FormatError(
            f"{where(source, net)}: SynapseMode={mode!r}; ens3 has fixed synapse strengths only (conventional)"
        )
    neuron_nodes = net.find_all("Neuron")
    if not neuron_nodes:
        raise FormatError(f"{where(source, net)} holds no <Neuron>")
    roles, biases, decays, fixed = [], [], [], []
    for node in neuron_nodes:
        layer = required(source, node, "Layer")
        if layer not in _LAYERS:
            hint = "read-buffer neurons are not supported" if layer == "read-buffer" else "use input, output or hidden"
            raise FormatError(f"{where(source, node)}: Layer={layer!r}; {hint}")
        roles.append(_LAYERS[layer])
        biases.append(number(source, node, "Bias"))
        decays.append(number(source, node, "Kappa", default=0.0))
        fixed.append(_fixed(source, node))
    pairs: list[tuple[int, int]] = []
    weights: dict[tuple[int, int], tuple[float, bool]] = {}
    for target, node in enumerate(neuron_nodes):
        for syn in node.find_all("Synapse"):
            src = integer(source, syn, "Source")
            if src >= len(neuron_nodes):
                raise FormatError(
                    f"{where(source, syn)}: Source={src} but the net has only {len(neuron_nodes)} neurons "
                    f"(0…{len(neuron_nodes) - 1})"
                )
            if (src, target) in weights:
                raise FormatError(f"{where(source, syn)}: a second synapse from neuron {src} into the same neuron")
            pairs.append((src, target))
            weights[(src, target)] = (number(source, syn, "Strength"), _fixed(source, syn))
    kept = _kept(net, len(neuron_nodes), set(pairs))
    ids = [entry[0] for entry in kept["neurons"]] if kept.get("neurons") else list(range(len(neuron_nodes)))
    labels = [entry[1] for entry in kept["neurons"]] if kept.get("neurons") else _default_labels(roles)
    order = kept.get("order") or list(range(len(neuron_nodes)))
    pairs = [tuple(p) for p in kept.get("synapses") or pairs]  # type: ignore[misc]
    neurons = tuple(
        Neuron(ids[p], roles[p], bias=biases[p], decay=decays[p], label=labels[p], fixed=fixed[p]) for p in order
    )
    synapses = tuple(Synapse(ids[s], ids[t], weights[(s, t)][0], fixed=weights[(s, t)][1]) for s, t in pairs)
    try:
        return NeuroModule(neurons, synapses, name=kept.get("name", default_name), meta=kept.get("meta", {}))
    except NetworkError as exc:
        raise FormatError(f"{source}: {exc}") from None


def _fixed(source: str, node: Node) -> bool:
    process = required(source, node, "Process")
    if process not in _PROCESS_FIXED:
        raise FormatError(f"{where(source, node)}: Process={process!r}; use static, consistent or dynamic")
    return _PROCESS_FIXED[process]


def _default_labels(roles: list[str]) -> list[str]:
    counts = {"input": 0, "output": 0, "hidden": 0}
    labels = []
    for role in roles:
        counts[role] += 1
        labels.append(f"{role[0].upper()}{counts[role]}")
    return labels


def _kept(net: Node, n: int, pairs: set[tuple[int, int]]) -> dict[str, Any]:
    """What ens3 kept in its comment, as far as it still fits the XML (someone may have edited it)."""
    for text in net.comments:
        text = text.strip()
        if not text.startswith(_COMMENT_TAG):
            continue
        try:
            kept = json.loads(text[len(_COMMENT_TAG) :])
        except json.JSONDecodeError:
            return {}
        if not isinstance(kept, dict):
            return {}
        result: dict[str, Any] = {}
        if isinstance(kept.get("name"), str):
            result["name"] = kept["name"]
        if isinstance(kept.get("meta"), dict):
            result["meta"] = kept["meta"]
        neurons, order = kept.get("neurons"), kept.get("order")
        if (
            isinstance(neurons, list)
            and len(neurons) == n
            and all(
                isinstance(e, list)
                and len(e) == 2
                and isinstance(e[0], int)
                and not isinstance(e[0], bool)
                and (e[1] is None or isinstance(e[1], str))
                for e in neurons
            )
            and len({e[0] for e in neurons}) == n
            and isinstance(order, list)
            and all(type(k) is int for k in order)
            and sorted(order) == list(range(n))
        ):
            result["neurons"], result["order"] = neurons, order
            synapses = kept.get("synapses")
            if (
                isinstance(synapses, list)
                and all(isinstance(p, list) and len(p) == 2 and all(type(x) is int for x in p) for p in synapses)
                and len(synapses) == len(pairs)
                and {tuple(p) for p in synapses} == pairs
            ):
                result["synapses"] = synapses
        return result
    return {}


def _individuals(root: Node, source: str, stem: str) -> list[Individual]:
    found = []
    for g, generation in enumerate(root.find_all("Generation")):
        gen_index = _optional_int(source, generation, "Index", g)
        for p, population in enumerate(generation.find_all("Population")):
            pop_name = population.attrib.get("Name", str(p))
            for k, evo in enumerate(population.find_all("EvoObject")):
                net = evo.find("Net")
                if net is None:
                    raise FormatError(f"{where(source, evo)} holds no <Net>")
                index = _optional_int(source, evo, "Index", k)
                if "SysPerf" in evo.attrib:
                    system = number(source, evo, "SysPerf")
                elif "SystemPerformance" in net.attrib:
                    system = number(source, net, "SystemPerformance")
                else:
                    raise FormatError(
                        f"{where(source, evo)} has no SysPerf attribute (nor its <Net> a SystemPerformance)"
                    )
                raw = number(source, evo, "OutPerf", default=number(source, net, "OutputPerformance", default=system))
                pin = _optional_int(source, evo, "PIN", None)
                module = from_node(net, source, default_name=stem)
                meta = dict(module.meta)
                meta["isee"] = {
                    "generation": gen_index,
                    "population": pop_name,
                    "index": index,
                    "system_fitness": system,
                    "raw_fitness": raw,
                    "pin": pin,
                }
                if not module.name or module.name == stem:
                    module = module.with_(name=f"{stem}-gen{gen_index}-{pop_name}-{index}")
                found.append(
                    Individual(
                        generation=gen_index,
                        population=pop_name,
                        index=index,
                        system_fitness=system,
                        raw_fitness=raw,
                        age=_optional_int(source, evo, "Age", None),
                        pin=pin,
                        parent_pin=_optional_int(source, evo, "ParentsPIN", None),
                        module=module.with_(meta=meta),
                    )
                )
    if not found:
        raise FormatError(f"{where(source, root)} holds no <Generation>/<Population>/<EvoObject> with a <Net>")
    return found


@overload
def _optional_int(source: str, node: Node, name: str, default: int) -> int: ...
@overload
def _optional_int(source: str, node: Node, name: str, default: None) -> int | None: ...
def _optional_int(source: str, node: Node, name: str, default: int | None) -> int | None:
    return integer(source, node, name) if name in node.attrib else default


def _choose(individuals: list[Individual], spec: str, source: str) -> NeuroModule:
    kind, _, value = spec.partition(":")
    if kind == "best" and not value:
        best = max(individuals, key=lambda ind: ind.system_fitness)  # max keeps the first on ties
        return best.module
    if kind in ("rank", "id") and value.isdigit():
        number_ = int(value)
        if kind == "rank":
            last = max(ind.generation for ind in individuals)
            ranked = sorted((ind for ind in individuals if ind.generation == last), key=lambda ind: -ind.system_fitness)
            if not 1 <= number_ <= len(ranked):
                raise FormatError(
                    f"{source}: --individual rank:{number_}: the last generation ({last}) has ranks 1 to {len(ranked)}"
                )
            return ranked[number_ - 1].module
        matches = [ind for ind in individuals if ind.pin == number_]
        if not matches:
            raise FormatError(f"{source}: --individual id:{number_}: no <EvoObject> with PIN={number_}")
        return matches[-1].module
    raise FormatError(f"--individual {spec!r}: use best, rank:K or id:N")
