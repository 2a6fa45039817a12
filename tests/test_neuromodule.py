"""The neuro-module model and its JSON format: round trips and every refusal DESIGN.md names."""

from __future__ import annotations

import copy
import json
import math

import pytest

from ens3 import FORMAT, NeuroModule, Neuron, Synapse
from ens3.errors import NetworkError
from ens3.neuromodule import empty

VALID = {
    "format": FORMAT,
    "name": "simple-auditory",
    "transfer": "tanh",
    "neurons": [
        {"id": 0, "role": "input", "label": "I1"},
        {"id": 5, "role": "hidden", "bias": 0.25, "decay": 0.5, "fixed": True},
        {"id": 1, "role": "output", "label": "O1", "bias": -0.1},
    ],
    "synapses": [
        {"source": 0, "target": 1, "weight": 1.0},
        {"source": 1, "target": 1, "weight": 2.45, "fixed": False},
        {"source": 5, "target": 1, "weight": -3.0, "fixed": True},
        {"source": 0, "target": 5, "weight": 0.5},
    ],
    "meta": {"figure": "Fig. 5.2"},
}


def test_round_trip_through_dict_and_file(tmp_path):
    module = NeuroModule.from_dict(VALID)
    assert [n.id for n in module.neurons] == [0, 5, 1]
    assert module.neurons[1] == Neuron(5, "hidden", bias=0.25, decay=0.5, fixed=True)
    assert module.synapses[2] == Synapse(5, 1, -3.0, fixed=True)
    assert (module.n_inputs, module.n_outputs, len(module.hidden)) == (1, 1, 1)
    path = tmp_path / "net.json"
    module.save(path)
    again = NeuroModule.load(path)
    assert again == module
    assert again.to_dict() == module.to_dict()
    assert json.loads(path.read_text())["format"] == FORMAT


def test_defaults_are_optional_and_left_out_when_saving():
    doc = {"format": FORMAT, "neurons": [{"id": 0, "role": "output"}]}
    module = NeuroModule.from_dict(doc)
    assert module.neurons[0] == Neuron(0, "output")
    saved = module.to_dict()
    assert saved["neurons"] == [{"id": 0, "role": "output"}]
    assert saved["synapses"] == []


def test_labels_and_index():
    module = NeuroModule.from_dict(VALID)
    assert module.labels() == ["I1", "hidden 5", "O1"]
    assert module.index_of(1) == 2
    with pytest.raises(NetworkError, match="no neuron with id 9"):
        module.index_of(9)


def test_empty_network_has_inputs_and_outputs_only():
    module = empty(2, 3)
    assert (module.n_inputs, module.n_outputs, len(module.hidden), len(module.synapses)) == (2, 3, 0, 0)
    assert [n.label for n in module.neurons] == ["I1", "I2", "O1", "O2", "O3"]


def _broken(change):
    doc = copy.deepcopy(VALID)
    change(doc)
    return doc


INVALID = [
    ("unknown format", lambda d: d.update(format="ens3.neuromodule/9"), r"unknown format 'ens3.neuromodule/9'"),
    ("missing format", lambda d: d.pop("format"), r"unknown format None"),
    (
        "synapse into an input",
        lambda d: d["synapses"].append({"source": 1, "target": 0, "weight": 1.0}),
        r"synapse #4 \(1 -> 0\): synapse into input neuron 0",
    ),
    (
        "unknown source id",
        lambda d: d["synapses"].append({"source": 7, "target": 1, "weight": 1.0}),
        r"synapse #4 \(7 -> 1\): unknown source neuron id 7",
    ),
    (
        "unknown target id",
        lambda d: d["synapses"].append({"source": 0, "target": 8, "weight": 1.0}),
        r"synapse #4 \(0 -> 8\): unknown target neuron id 8",
    ),
    (
        "duplicate synapse",
        lambda d: d["synapses"].append({"source": 0, "target": 1, "weight": 3.0}),
        r"synapse #4 \(0 -> 1\): duplicate synapse",
    ),
    (
        "nan weight",
        lambda d: d["synapses"][1].update(weight=math.nan),
        r"synapse #1 \(1 -> 1\): weight must be a finite",
    ),
    ("inf bias", lambda d: d["neurons"][2].update(bias=math.inf), r"neuron #2 \(id 1\): bias must be a finite"),
    ("nan decay", lambda d: d["neurons"][1].update(decay=math.nan), r"neuron #1 \(id 5\): decay must be a finite"),
    ("bias on an input", lambda d: d["neurons"][0].update(bias=0.5), r"neuron #0 \(id 0\): bias on an input neuron"),
    ("decay on an input", lambda d: d["neurons"][0].update(decay=0.5), r"neuron #0 \(id 0\): decay on an input neuron"),
    (
        "decay out of range",
        lambda d: d["neurons"][1].update(decay=1.5),
        r"neuron #1 \(id 5\): decay must lie in \[0, 1\]",
    ),
    (
        "duplicate neuron id",
        lambda d: d["neurons"].append({"id": 5, "role": "hidden"}),
        r"neuron #3 \(id 5\): duplicate neuron id 5",
    ),
    (
        "negative id",
        lambda d: d["neurons"].append({"id": -1, "role": "hidden"}),
        r"neuron #3: id must be a non-negative",
    ),
    ("non-integer id", lambda d: d["neurons"][1].update(id=5.5), r"neuron #1: \"id\" must be an integer"),
    ("unknown role", lambda d: d["neurons"][1].update(role="sensor"), r"neuron #1 \(id 5\): unknown role 'sensor'"),
    ("unknown neuron key", lambda d: d["neurons"][1].update(bais=1.0), r"neuron #1 has unknown key\(s\) 'bais'"),
    ("unknown synapse key", lambda d: d["synapses"][0].update(weigth=1.0), r"synapse #0 has unknown key\(s\) 'weigth'"),
    ("missing weight", lambda d: d["synapses"][0].pop("weight"), r"synapse #0 has no \"weight\""),
    ("string weight", lambda d: d["synapses"][0].update(weight="1.0"), r"synapse #0: \"weight\" must be a number"),
    (
        "fixed not a bool",
        lambda d: d["synapses"][0].update(fixed="yes"),
        r"synapse #0: \"fixed\" must be true or false",
    ),
    ("unknown transfer", lambda d: d.update(transfer="sigmoid"), r"unknown transfer function 'sigmoid'"),
    ("neurons not a list", lambda d: d.update(neurons={}), r"\"neurons\" must be a list"),
    ("no neurons", lambda d: (d.update(neurons=[]), d.update(synapses=[])), r"the network has no neurons"),
    ("huge integer weight", lambda d: d["synapses"][0].update(weight=10**400), r"must be a finite number, got an int"),
    ("rate not a number", lambda d: d.update(meta={"rate_hz": "fast"}), r"meta: rate_hz .* must be a positive number"),
    ("rate zero", lambda d: d.update(meta={"rate_hz": 0}), r"meta: rate_hz .* must be a positive number, got 0"),
]


@pytest.mark.parametrize(("case", "change", "message"), INVALID, ids=[c[0] for c in INVALID])
def test_invalid_documents_are_refused_naming_the_entry(case, change, message, tmp_path):
    doc = _broken(change)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doc))  # json writes NaN/Infinity, as a careless tool would
    with pytest.raises(NetworkError, match=message) as info:
        NeuroModule.load(path)
    assert str(info.value).startswith(f"{path}: ")


def test_not_json_and_missing_file(tmp_path):
    path = tmp_path / "net.json"
    path.write_text('{"format": ')
    with pytest.raises(NetworkError, match=r"net.json: not valid JSON \(line 1"):
        NeuroModule.load(path)
    path.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(NetworkError, match=r"net.json: not valid JSON \(nested too deeply"):
        NeuroModule.load(path)
    path.write_bytes(b'{"format": \xe9}')
    with pytest.raises(NetworkError, match=r"net.json: cannot read the network file \(.utf-8"):
        NeuroModule.load(path)
    with pytest.raises(NetworkError, match=r"nope.json: no such network file"):
        NeuroModule.load(tmp_path / "nope.json")
    with pytest.raises(NetworkError, match="expected a JSON object"):
        NeuroModule.from_dict([1, 2])


def test_construction_in_python_is_validated_too():
    with pytest.raises(NetworkError, match="synapse into input neuron 0"):
        NeuroModule((Neuron(0, "input"), Neuron(1, "output")), (Synapse(1, 0, 1.0),))
    module = NeuroModule((Neuron(0, "input"), Neuron(1, "output")), (Synapse(0, 1, 1.0),))
    with pytest.raises(NetworkError, match="duplicate synapse"):
        module.with_(synapses=module.synapses + (Synapse(0, 1, 2.0),))


def test_save_leaves_only_the_file(tmp_path):
    path = tmp_path / "net.json"
    NeuroModule.from_dict(VALID).save(path)
    before = path.read_text()
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind
    assert NeuroModule.load(path).to_dict() == json.loads(before)
