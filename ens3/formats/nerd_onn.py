"""NERD's ``.onn`` network format (``<net version="NERD XML V1.0">``), as NERD's NeuralNetworkIONerdV1Xml reads it.

Each ``<neuron id bias name>`` carries its kind as a property (``TYPE_INPUT``, ``TYPE_OUTPUT``, none
for hidden), its ``tanh`` transfer function and ``AdditiveTD`` activation function (NERD's additive
discrete-time neuron, the model of SPEC §2), and the ``<synapse source strength id>`` elements that end
in it. NERD keeps the ids, so ens3's neuron ids and labels (NERD's neuron names) survive as they are.

ens3 adds properties NERD stores and passes on untouched: ``Protected`` (NERD's own tag: evolution
leaves the element alone) for ``fixed``; ``ens3.decay`` for a decay κ ≠ 0 (NERD's AdditiveTD has no
decay, so NERD itself runs such a neuron without it: a warning says so on export); ``ens3.name`` and
``ens3.meta`` on the net; and ``_LOCATION`` so NERD's editor draws inputs at the bottom and outputs
at the top. Synapse ids follow the ens3 synapse order, which reading restores.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path
from typing import Any

from ens3.errors import NetworkError
from ens3.files import write_text
from ens3.formats._xml import (
    FormatError,
    LossWarning,
    Node,
    attr,
    fmt_float,
    integer,
    number,
    parse,
    read_bytes,
    where,
    xml_text,
)
from ens3.neuromodule import NeuroModule, Neuron, Role, Synapse

NAME = "nerd-onn"
VERSIONS = ("NERD XML V1.0", "ORCS XML V1.0")
TYPE_INPUT, TYPE_OUTPUT = "TYPE_INPUT", "TYPE_OUTPUT"
PROTECTED = "Protected"
DECAY, NET_NAME, NET_META = "ens3.decay", "ens3.name", "ens3.meta"
TRANSFER, ACTIVATION, SYNAPSE_FUNCTION = "tanh", "AdditiveTD", "SimpleUpdateFunction"


# --- writing -------------------------------------------------------------------------------------


def to_xml(module: NeuroModule) -> str:
    """The module as a NERD ``.onn`` document (text)."""
    from ens3.formats.drawing import layout

    where_ = layout(module)
    base = max(n.id for n in module.neurons) + 1  # synapse ids must not collide with neuron ids
    incoming: dict[int, list[tuple[int, Synapse]]] = {n.id: [] for n in module.neurons}
    for k, s in enumerate(module.synapses):
        incoming[s.target].append((base + k, s))
    out = ['<?xml version="1.0" encoding="UTF-8"?>', f"<net{attr('version', VERSIONS[0])}>"]
    name = xml_text(module.name, "the network name")
    out += _properties("    ", [(NET_NAME, name), (NET_META, json.dumps(module.meta, ensure_ascii=True))])
    out.append(f"    <defaultTransferFunction{attr('name', TRANSFER)}/>")
    out.append(f"    <defaultActivationFunction{attr('name', ACTIVATION)}/>")
    out.append(f"    <defaultSynapseFunction{attr('name', SYNAPSE_FUNCTION)}/>")
    for n in module.neurons:
        x, y = where_[n.id]
        props = [(TYPE_INPUT, "")] if n.role == "input" else [(TYPE_OUTPUT, "")] if n.role == "output" else []
        props.append(("_LOCATION", f"{100 * x + 0.0:g},{-100 * y + 0.0:g},0"))  # NERD's y axis points down the screen
        if n.fixed:
            props.append((PROTECTED, ""))
        if n.decay != 0.0:
            props.append((DECAY, fmt_float(n.decay)))
        label = xml_text(n.label or "", f"the label of neuron {n.id}")
        out.append(f"    <neuron{attr('id', n.id)}{attr('bias', fmt_float(n.bias))}{attr('name', label)}>")
        out += _properties("        ", props)
        out.append(f"        <transferFunction{attr('name', TRANSFER)}/>")
        out.append(f"        <activationFunction{attr('name', ACTIVATION)}/>")
        for synapse_id, s in incoming[n.id]:
            out.append(
                f"        <synapse{attr('source', s.source)}{attr('strength', fmt_float(s.weight))}"
                f"{attr('id', synapse_id)}>"
            )
            if s.fixed:
                out += _properties("            ", [(PROTECTED, "")])
            out.append(f"            <synapseFunction{attr('name', SYNAPSE_FUNCTION)}/>")
            out.append("        </synapse>")
        out.append("    </neuron>")
    out.append("</net>")
    return "\n".join(out) + "\n"


def _properties(indent: str, props: list[tuple[str, str]]) -> list[str]:
    if not props:
        return []
    lines = [f"{indent}<properties>"]
    lines += [f"{indent}    <prop{attr('name', name)}{attr('value', value)}/>" for name, value in props]
    lines.append(f"{indent}</properties>")
    return lines


def write(module: NeuroModule, path: str | os.PathLike[str]) -> list[Path]:
    """Write the module as a NERD ``.onn`` file; returns the files written."""
    decaying = [n.label or str(n.id) for n in module.neurons if n.decay != 0.0]
    if decaying:
        warnings.warn(
            f"NERD's AdditiveTD neurons have no decay: the decay of {', '.join(decaying)} is kept as the "
            f"property {DECAY} (ens3 reads it back) but NERD runs them without it",
            LossWarning,
            stacklevel=2,
        )
    path = Path(path)
    write_text(path, to_xml(module))
    return [path]


# --- reading -------------------------------------------------------------------------------------


def load(path: str | os.PathLike[str]) -> NeuroModule:
    """A network from a NERD ``.onn`` file."""
    path = Path(path)
    return from_text(read_bytes(path, "NERD .onn"), str(path), default_name=path.stem)


def from_text(text: str | bytes, source: str = "network", default_name: str = "") -> NeuroModule:
    """A network from the text of a NERD ``.onn`` document, refusing what ens3 cannot run."""
    root = parse(text, source)
    if root.tag != "net":
        raise FormatError(f"{where(source, root)} is not a NERD network; expected the root element <net>")
    version = root.attrib.get("version")
    if version not in VERSIONS:
        raise FormatError(f'{where(source, root)}: version={version!r}; expected "NERD XML V1.0"')
    default_tf = _function(source, root, "defaultTransferFunction", TRANSFER)
    default_af = _function(source, root, "defaultActivationFunction", ACTIVATION)
    net_props = _props(source, root)
    neurons: list[Neuron] = []
    synapses: list[tuple[int, Synapse]] = []
    for node in root.find_all("neuron"):
        neuron_id = integer(source, node, "id")
        props = _props(source, node)
        if TYPE_INPUT in props and TYPE_OUTPUT in props:
            raise FormatError(f"{where(source, node)} (id {neuron_id}) is tagged both {TYPE_INPUT} and {TYPE_OUTPUT}")
        role: Role = "input" if TYPE_INPUT in props else "output" if TYPE_OUTPUT in props else "hidden"
        tf = _function(source, node, "transferFunction", default_tf)
        af = _function(source, node, "activationFunction", default_af)
        if tf != TRANSFER:
            raise FormatError(f"{where(source, node)} (id {neuron_id}): transfer function {tf!r}; ens3 runs tanh only")
        if af != ACTIVATION:
            raise FormatError(
                f"{where(source, node)} (id {neuron_id}): activation function {af!r}; ens3 runs {ACTIVATION} "
                "(additive, discrete time) only"
            )
        decay = 0.0
        if DECAY in props:
            decay = _prop_number(source, node, DECAY, props[DECAY])
        name = node.attrib.get("name", "")
        neurons.append(
            Neuron(
                neuron_id,
                role,
                bias=number(source, node, "bias", default=0.0),
                decay=decay,
                label=name or None,
                fixed=PROTECTED in props,
            )
        )
        for syn in node.find_all("synapse"):
            synapses.append(_synapse(source, syn, neuron_id))
    if not neurons:
        raise FormatError(f"{where(source, root)} holds no <neuron>")
    known = {n.id for n in neurons}
    for _, s in synapses:
        if s.source not in known:
            raise FormatError(
                f"{source}: the synapse {s.source} -> {s.target} names source neuron {s.source}, which the net lacks"
            )
    meta: dict[str, Any] = {}
    if NET_META in net_props:
        try:
            meta = json.loads(net_props[NET_META])
        except json.JSONDecodeError:
            meta = None  # type: ignore[assignment]
        if not isinstance(meta, dict):
            raise FormatError(f"{where(source, root)}: property {NET_META} is not a JSON object")
    name = net_props.get(NET_NAME, default_name)
    ordered = tuple(s for _, s in sorted(synapses, key=lambda pair: pair[0]))
    try:
        return NeuroModule(tuple(neurons), ordered, name=name, meta=meta)
    except NetworkError as exc:
        raise FormatError(f"{source}: {exc}") from None


def _synapse(source: str, node: Node, target: int) -> tuple[int, Synapse]:
    if node.find("synapse") is not None:
        raise FormatError(
            f"{where(source, node)}: a synapse ending on a synapse (modulation); ens3 synapses end on neurons only"
        )
    if node.attrib.get("enabled", "true").strip().lower() in ("false", "0"):
        raise FormatError(f"{where(source, node)}: a disabled synapse; enable or delete it in NERD first")
    synapse_id = integer(source, node, "id")
    src = integer(source, node, "source")
    props = _props(source, node)
    return synapse_id, Synapse(src, target, number(source, node, "strength"), fixed=PROTECTED in props)


def _function(source: str, parent: Node, tag: str, default: str) -> str:
    node = parent.find(tag)
    if node is None:
        return default
    name = node.attrib.get("name")
    if not name:
        raise FormatError(f"{where(source, node)} has no name attribute")
    return name


def _props(source: str, node: Node) -> dict[str, str]:
    section = node.find("properties")
    if section is None:
        return {}
    props = {}
    for prop in section.find_all("prop"):
        name = prop.attrib.get("name")
        if not name:
            raise FormatError(f"{where(source, prop)} has no name")
        props[name] = prop.attrib.get("value", "")
    return props


def _prop_number(source: str, node: Node, name: str, text: str) -> float:
    probe = Node("prop", {"value": text}, node.line)
    try:
        return number(source, probe, "value")
    except FormatError:
        raise FormatError(f"{where(source, node)}: property {name}={text!r} is not a finite number") from None
