"""Export to controller code and foreign network formats, import from ISEE and NERD, drawings (issue 7).

The generated C and Python must reproduce ``hinton.execute`` over 10 000 steps within 1e-12. Random
networks use moderate values (|w| ≤ 1.5, |b| ≤ 1, κ ∈ [0, 0.9], inputs in [−1, 1]) so that no chaos
could amplify an ulp; in fact the generated code repeats Hinton's arithmetic and agrees to the bit.
"""

from __future__ import annotations

import importlib
import json
import re
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hinton
from ens3.cli import main
from ens3.cli.networks import resolve_network
from ens3.errors import Ens3Error
from ens3.formats import (
    FORMATS,
    FormatError,
    LossWarning,
    c_code,
    drawing,
    evosun_xml,
    export,
    format_for_suffix,
    load_network,
    nerd_onn,
)
from ens3.neuromodule import NeuroModule, Neuron, Synapse
from tasks import load_module, module_names

ROOT = Path(__file__).resolve().parent.parent
EXAMPLE = ROOT / "examples" / "sine-100-1000hz-48k.wav"
GCC = shutil.which("gcc")
STRICT = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"]
STEPS = 10_000


# --- random networks -----------------------------------------------------------------------------


def random_module(seed: int, n_inputs: int | None = None) -> NeuroModule:
    """A recurrent network with self-connections, decay, fixed parts, odd ids and a shuffled neuron order."""
    rng = np.random.default_rng(seed)
    n_in = int(rng.integers(1, 5)) if n_inputs is None else n_inputs
    n_out, n_hid = int(rng.integers(1, 4)), int(rng.integers(0, 5))
    roles = ["input"] * n_in + ["output"] * n_out + ["hidden"] * n_hid
    ids = [int(i) for i in rng.choice(200, size=len(roles), replace=False)]
    counts = {"input": 0, "output": 0, "hidden": 0}
    neurons = []
    for neuron_id, role in zip(ids, roles):
        counts[role] += 1
        computing = role != "input"
        neurons.append(
            Neuron(
                neuron_id,
                role,
                bias=float(rng.uniform(-1, 1)) if computing else 0.0,
                decay=float(rng.uniform(0, 0.9)) if computing and rng.random() < 0.5 else 0.0,
                label=f"{role[0].upper()}{counts[role]}" if rng.random() < 0.8 else None,
                fixed=bool(rng.random() < 0.2),
            )
        )
    order = rng.permutation(len(neurons))
    neurons = [neurons[k] for k in order]
    synapses = []
    for src in neurons:
        for tgt in neurons:
            if tgt.role == "input":
                continue
            if rng.random() < (0.6 if src.id == tgt.id else 0.4):
                synapses.append(Synapse(src.id, tgt.id, float(rng.uniform(-1.5, 1.5)), fixed=bool(rng.random() < 0.2)))
    synapses = [synapses[k] for k in rng.permutation(len(synapses))]
    return NeuroModule(tuple(neurons), tuple(synapses), name=f"random-{seed}", meta={"seed": seed, "note": "a--b"})


def random_inputs(seed: int, n_inputs: int, steps: int = STEPS) -> np.ndarray:
    rng = np.random.default_rng(10_000 + seed)
    t = np.arange(steps)[:, None]
    freq = rng.uniform(0.001, 0.05, size=(1, n_inputs))
    x = 0.7 * np.sin(2 * np.pi * freq * t + rng.uniform(0, 6, size=(1, n_inputs)))
    x += 0.3 * rng.uniform(-1, 1, size=(steps, n_inputs))
    return np.clip(x, -1, 1).reshape(steps, n_inputs)


def oscillator_without_inputs() -> NeuroModule:
    return load_module("so2-oscillator")


def edge_modules() -> list[NeuroModule]:
    """Odd shapes a code generator must survive: no inputs, no synapses, no outputs."""
    only_io = NeuroModule((Neuron(3, "input"), Neuron(5, "output", bias=0.25)), (), name="no-synapses")
    no_out = NeuroModule((Neuron(0, "input"), Neuron(1, "hidden")), (Synapse(0, 1, 0.5),), name="no-outputs")
    return [oscillator_without_inputs(), only_io, no_out]


CODE_MODULES = [random_module(seed) for seed in range(8)] + [random_module(99, n_inputs=0)] + edge_modules()
CODE_MODULES += [load_module(name) for name in module_names()]


def hinton_trace(module: NeuroModule, x: np.ndarray) -> np.ndarray:
    return hinton.execute(module, x)


def _inputs_for(k: int, module: NeuroModule) -> np.ndarray:
    return random_inputs(k, module.n_inputs) if module.n_inputs else np.empty((STEPS, 0))


# --- C -------------------------------------------------------------------------------------------


def _main_c(count: int) -> str:
    """A test driver: per network, scramble the state, reset, run every input row, dump state and outputs."""
    lines = ["#include <stdio.h>", "#include <stdlib.h>"]
    lines += [f'#include "net{k}.h"' for k in range(count)]
    for k in range(count):
        m = f"NET{k}"
        lines += [
            f"static int run{k}(const char *in, const char *out, long steps)",
            "{",
            f"    net{k}_state s;",
            f"    double x[{m}_N_INPUTS + 1], y[{m}_N_OUTPUTS + 1];",
            "    long t;",
            '    FILE *fi = fopen(in, "rb"), *fo = fopen(out, "wb");',
            "    if (!fi || !fo) return 1;",
            f"    net{k}_reset(&s);",
            "    for (t = 0; t < 7; ++t) {",  # disturb the state, then reset must bring it to rest
            f"        int j; for (j = 0; j < {m}_N_INPUTS; ++j) x[j] = 0.9;",
            f"        net{k}_step(&s, x, y);",
            "    }",
            f"    net{k}_reset(&s);",
            "    for (t = 0; t < steps; ++t) {",
            f"        if (fread(x, sizeof(double), {m}_N_INPUTS, fi) != (size_t){m}_N_INPUTS) return 2;",
            f"        net{k}_step(&s, x, y);",
            f"        fwrite(s.output, sizeof(double), {m}_N_NEURONS, fo);",
            f"        fwrite(y, sizeof(double), {m}_N_OUTPUTS, fo);",
            "    }",
            "    fclose(fi); fclose(fo);",
            "    return 0;",
            "}",
        ]
    lines += [
        "int main(int argc, char **argv)",
        "{",
        "    long steps;",
        "    if (argc < 2) return 3;",
        "    steps = atol(argv[1]);",
    ]
    for k in range(count):
        lines.append(f'    if (run{k}("in{k}.bin", "out{k}.bin", steps)) return 10 + {k};')
    lines += ["    return 0;", "}"]
    return "\n".join(lines) + "\n"


@pytest.mark.skipif(GCC is None, reason="needs gcc")
def test_c_export_compiles_strictly_and_reproduces_hinton(tmp_path):
    """Every network (random ones, odd shapes, the whole library) as one C program, each with its own prefix."""
    sources = []
    for k, module in enumerate(CODE_MODULES):
        written = export(module, "c", tmp_path / f"net{k}.c", prefix=f"net{k}")
        assert written == [tmp_path / f"net{k}.c", tmp_path / f"net{k}.h"]
        header = written[1].read_text()
        for macro, value in (
            ("N_INPUTS", module.n_inputs),
            ("N_OUTPUTS", module.n_outputs),
            ("N_NEURONS", module.n_neurons),
        ):
            assert f"#define NET{k}_{macro} {value}\n" in header
        assert f"void net{k}_step(net{k}_state *s, const double *inputs, double *outputs);" in header
        source = written[0].read_text()
        assert "malloc" not in source and "static double net" in source  # no heap; only the static transfer function
        assert not re.search(r"^(static )?(double|int|float)\s+\w+\s*(\[|=|;)", source, re.M), "no file-scope variables"
        sources.append(written[0])
        _inputs_for(k, module).tofile(tmp_path / f"in{k}.bin")
    (tmp_path / "main.c").write_text(_main_c(len(CODE_MODULES)))
    for src in sources:  # each translation unit on its own, also under -pedantic
        subprocess.run(
            [GCC, *STRICT, "-pedantic", "-c", str(src), "-o", str(src.with_suffix(".o"))],
            check=True,
            capture_output=True,
            cwd=tmp_path,
        )
    build = subprocess.run(
        [GCC, *STRICT, "-o", "prog", "main.c", *map(str, sources), "-lm"], capture_output=True, text=True, cwd=tmp_path
    )
    assert build.returncode == 0, build.stderr
    assert build.stderr == ""  # warning-free
    subprocess.run([str(tmp_path / "prog"), str(STEPS)], check=True, cwd=tmp_path)
    worst = 0.0
    for k, module in enumerate(CODE_MODULES):
        expected = hinton_trace(module, _inputs_for(k, module))
        raw = np.fromfile(tmp_path / f"out{k}.bin").reshape(STEPS, module.n_neurons + module.n_outputs)
        state, outputs = raw[:, : module.n_neurons], raw[:, module.n_neurons :]
        worst = max(worst, float(np.abs(state - expected).max()))
        outs = [i for i, n in enumerate(module.neurons) if n.role == "output"]
        np.testing.assert_array_equal(outputs, state[:, outs])
    assert worst <= 1e-12, worst
    print(f"max |C - hinton| over {len(CODE_MODULES)} networks x {STEPS} steps: {worst:.3g}")


def test_c_names_follow_the_file_and_the_prefix(tmp_path):
    written = export(load_module("simple-auditory"), "c", tmp_path / "ctrl", prefix="amos")
    assert [p.name for p in written] == ["ctrl.c", "ctrl.h"]
    source, header = (p.read_text() for p in written)
    assert '#include "ctrl.h"' in source
    assert "typedef struct" in header and "} amos_state;" in header and "#define AMOS_N_NEURONS 2" in header
    assert "void amos_reset(amos_state *s);" in header
    with pytest.raises(Exception, match="C identifier"):
        c_code.generate(load_module("simple-auditory"), prefix="2fast")


INJECTING = NeuroModule(
    (
        Neuron(0, "input", label="*/ x = 1; /*"),
        Neuron(1, "output", bias=0.5, label="/*/"),
        Neuron(2, "hidden", label="a*//b"),
    ),
    (Synapse(0, 1, 1.0), Synapse(2, 1, 0.5), Synapse(0, 2, -1.0)),
    name="*/ int y; /*",
)
INPUTS_ONLY = NeuroModule((Neuron(0, "input"), Neuron(1, "input")), (), name="inputs-only")


def _code_outside_comments(text: str) -> str:
    return re.sub(r"/\*.*?\*/", " ", text, flags=re.S)


def test_names_and_labels_cannot_end_a_c_comment(tmp_path):
    for text in c_code.generate(INJECTING):
        code = _code_outside_comments(text)
        assert "int y" not in code and "x = 1" not in code and "/*" not in code and "*/" not in code
        assert all("/*" not in body for body in re.findall(r"/\*(.*?)\*/", text, flags=re.S))  # GCC's -Wcomment
    with pytest.raises(Exception, match="#include"):
        export(INJECTING, "c", tmp_path / 'a"b.c')


@pytest.mark.skipif(GCC is None, reason="needs gcc")
@pytest.mark.parametrize("module", [INJECTING, INPUTS_ONLY], ids=["names-that-end-comments", "inputs-only"])
def test_c_export_of_an_awkward_network_compiles_warning_free(tmp_path, module):
    export(module, "c", tmp_path / "net.c")
    build = subprocess.run([GCC, *STRICT, "-pedantic", "-c", "net.c"], capture_output=True, text=True, cwd=tmp_path)
    assert build.returncode == 0 and build.stderr == "", build.stderr


# --- Python --------------------------------------------------------------------------------------


def _import_file(path: Path):
    """The generated module, imported as its user would: by its name, with its folder on the path (and forgotten
    again, so that the next test's file of the same name is imported afresh)."""
    sys.path.insert(0, str(path.parent))
    importlib.invalidate_caches()
    try:
        return importlib.import_module(path.stem)
    finally:
        sys.path.remove(str(path.parent))
        sys.modules.pop(path.stem, None)


def _run_python_controller(ctrl, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    state = ctrl.State()
    ctrl.step(state, [0.9] * ctrl.N_INPUTS)  # disturb, then reset must bring it to rest
    ctrl.reset(state)
    states, outputs = [], []
    for row in x:
        outputs.append(ctrl.step(state, row))
        states.append(list(state.output))
    return np.array(states), np.array(outputs).reshape(len(x), ctrl.N_OUTPUTS)


def _check_python_export(tmp_path, indices) -> float:
    worst = 0.0
    for k in indices:
        module = CODE_MODULES[k]
        path = export(module, "python", tmp_path / f"ctrl{k}.py")[0]
        source = path.read_text()
        assert re.findall(r"^(?:import|from) (\w+)", source, re.M) == ["math"]  # dependency-free
        ctrl = _import_file(path)
        assert (module.n_inputs, module.n_outputs, module.n_neurons) == (ctrl.N_INPUTS, ctrl.N_OUTPUTS, ctrl.N_NEURONS)
        assert list(ctrl.LABELS) == module.labels()
        x = _inputs_for(k, module)
        states, outputs = _run_python_controller(ctrl, x)
        expected = hinton_trace(module, x)
        worst = max(worst, float(np.abs(states - expected).max()))
        outs = [i for i, n in enumerate(module.neurons) if n.role == "output"]
        np.testing.assert_array_equal(outputs, states[:, outs])
    assert worst <= 1e-12, worst
    return worst


def test_python_export_reproduces_hinton(tmp_path):
    """Two random recurrent networks (decay, self-connections, several inputs/outputs), no inputs, the oscillator."""
    _check_python_export(tmp_path, [0, 7, 8, 9])


@pytest.mark.slow
def test_python_export_reproduces_hinton_for_every_test_network(tmp_path):
    worst = _check_python_export(tmp_path, range(len(CODE_MODULES)))
    print(f"max |Python - hinton| over {len(CODE_MODULES)} networks x {STEPS} steps: {worst:.3g}")


def test_python_controller_fills_a_given_buffer_and_checks_the_input_count(tmp_path):
    ctrl = _import_file(export(load_module("simple-auditory"), "python", tmp_path / "c.py")[0])
    state, buffer = ctrl.State(), [0.0]
    assert ctrl.step(state, [0.5], buffer) is buffer
    assert buffer == [hinton.execute(load_module("simple-auditory"), [[0.5]])[0, 1]]
    with pytest.raises(ValueError, match="expected 1 input"):
        ctrl.step(state, [0.1, 0.2])


# --- EvoSun XML and NERD .onn round trips --------------------------------------------------------

xml_chars = st.characters(blacklist_categories=("Cs", "Cc", "Cn"))  # what XML 1.0 can hold (and more)
labels = st.one_of(st.none(), st.text(xml_chars, min_size=1, max_size=12))
finite = st.floats(-20, 20, allow_nan=False, allow_infinity=False)


@st.composite
def modules(draw):
    n = draw(st.integers(1, 7))
    roles = draw(st.lists(st.sampled_from(["input", "hidden", "output"]), min_size=n, max_size=n))
    ids = draw(st.lists(st.integers(0, 10_000), min_size=n, max_size=n, unique=True))
    neurons = [
        Neuron(
            i,
            role,
            bias=0.0 if role == "input" else draw(finite),
            decay=0.0 if role == "input" else draw(st.sampled_from([0.0, 0.0, 0.5, 1.0, 0.123456789])),
            label=draw(labels),
            fixed=draw(st.booleans()),
        )
        for i, role in zip(ids, roles)
    ]
    pairs = [(s.id, t.id) for s in neurons for t in neurons if t.role != "input"]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=12)) if pairs else []
    synapses = [Synapse(s, t, draw(finite), fixed=draw(st.booleans())) for s, t in chosen]
    meta = draw(st.dictionaries(st.text(max_size=5), st.one_of(st.integers(), finite, st.text(max_size=8)), max_size=3))
    name = draw(st.text(xml_chars, max_size=10))
    return NeuroModule(tuple(neurons), tuple(synapses), name=name, meta=meta)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(modules())
def test_evosun_xml_round_trip_loses_nothing(module):
    back = evosun_xml.from_text(evosun_xml.to_xml(module))
    assert back.to_dict() == module.to_dict()


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(modules())
def test_nerd_onn_round_trip_loses_nothing(module):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", LossWarning)
        back = nerd_onn.from_text(nerd_onn.to_xml(module))
    assert back.to_dict() == module.to_dict()


@pytest.mark.parametrize("fmt, suffix", [("evosun-xml", ".xml"), ("nerd-onn", ".onn"), ("json", ".json")])
def test_files_round_trip_for_random_and_library_networks(tmp_path, fmt, suffix):
    for module in CODE_MODULES:
        path = tmp_path / f"net{suffix}"
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", LossWarning)
            export(module, fmt, path)
        assert load_network(path).to_dict() == module.to_dict()
        assert resolve_network(str(path)).to_dict() == module.to_dict()


def test_evosun_xml_is_what_isee_reads(tmp_path):
    """Neurons in ISEE's order (inputs, outputs, hidden), Source = position, static = fixed, Kappa = decay."""
    module = NeuroModule(
        (
            Neuron(7, "hidden", bias=0.5, decay=0.25, label="H"),
            Neuron(3, "output", bias=-1.0, fixed=True),
            Neuron(1, "input", label="I"),
        ),
        (Synapse(1, 7, 0.01), Synapse(7, 3, 32.0, fixed=True), Synapse(3, 3, 0.27), Synapse(3, 7, -2.0)),
    )
    text = evosun_xml.to_xml(module)
    root = __import__("xml.etree.ElementTree", fromlist=["x"]).fromstring(text.encode())
    assert root.tag == "Net" and root.attrib == {"Transferfunction": "tanh", "SynapseMode": "conventional"}
    layers = [(n.get("Layer"), n.get("Bias"), n.get("Process"), n.get("Kappa")) for n in root.findall("Neuron")]
    assert layers == [
        ("input", "0.0", "dynamic", None),
        ("output", "-1.0", "static", None),
        ("hidden", "0.5", "dynamic", "0.25"),
    ]
    synapses = [[(s.get("Source"), s.get("Strength"), s.get("Process")) for s in n.findall("Synapse")] for n in root]
    assert synapses == [
        [],
        [("1", "0.27", "dynamic"), ("2", "32.0", "static")],
        [("0", "0.01", "dynamic"), ("1", "-2.0", "dynamic")],
    ]
    assert (
        "<Neuron" in text
        and "/>\n  </Neuron>" in text
        and '<Neuron Bias="0.0" Layer="input" Process="dynamic">\n  </Neuron>' in text
    )


def _strip_ens3_comment(text: str) -> str:
    return re.sub(r"<!-- ens3\.neuromodule/1 .*? -->\n", "", text, flags=re.S)


def test_evosun_xml_from_another_tool_reads_in_isee_order(tmp_path):
    """Without ens3's comment (ISEE or NERD wrote the file): ids 0…n−1 in file order, labels I1/O1/H1, same network."""
    for seed in range(6):
        module = random_module(seed)
        back = evosun_xml.from_text(_strip_ens3_comment(evosun_xml.to_xml(module)), default_name="other")
        order = evosun_xml.isee_order(module)
        assert back.name == "other" and [n.id for n in back.neurons] == list(range(module.n_neurons))
        assert [n.role for n in back.neurons] == [module.neurons[k].role for k in order]
        for new, k in zip(back.neurons, order):
            old = module.neurons[k]
            assert (new.bias, new.decay, new.fixed) == (old.bias, old.decay, old.fixed)
        position = {module.neurons[k].id: p for p, k in enumerate(order)}
        assert {(position[s.source], position[s.target], s.weight, s.fixed) for s in module.synapses} == {
            (s.source, s.target, s.weight, s.fixed) for s in back.synapses
        }
        x = random_inputs(seed, module.n_inputs, 2000)
        np.testing.assert_allclose(hinton.execute(back, x), hinton.execute(module, x)[:, order], atol=1e-12, rtol=0)


ISEE_NET = """<?xml version="1.0" encoding="LATIN1"?>
<Net Transferfunction="tanh" LearningRule="none" SynapseMode="conventional">
  <Neuron Bias="0.0"
          Alpha="1.0"
          Beta="0.01"
          Layer="input"
          Process="static"
          DaleMode="undefined">
  </Neuron>
  <Neuron Bias="-0.1"
          Kappa="0.5"
          Layer="output"
          Process="consistent"
          DaleMode="undefined">
    <Synapse Source="0" Strength="1.0E-4" Process="static" SynapseType="excitatory" />
    <Synapse Source="1" Strength="2.45" Process="dynamic" SynapseType="excitatory" />
    <Synapse Source="2" Strength="-3.5E1" Process="dynamic" SynapseType="inhibitory" />
  </Neuron>
  <Neuron Bias="6.7" Layer="hidden" Process="dynamic"><Synapse Source="1" Strength="-1" Process="dynamic"/></Neuron>
</Net>
"""


def test_a_net_as_isee_writes_it(tmp_path):
    path = tmp_path / "isee.xml"
    path.write_bytes(ISEE_NET.encode("latin-1"))
    module = load_network(path)
    assert module.name == "isee"
    assert [(n.id, n.role, n.bias, n.decay, n.label, n.fixed) for n in module.neurons] == [
        (0, "input", 0.0, 0.0, "I1", True),
        (1, "output", -0.1, 0.5, "O1", False),
        (2, "hidden", 6.7, 0.0, "H1", False),
    ]  # consistent = may vary, may not be deleted: not ens3's fixed
    assert [(s.source, s.target, s.weight, s.fixed) for s in module.synapses] == [
        (0, 1, 1e-4, True),
        (1, 1, 2.45, False),
        (2, 1, -35.0, False),
        (1, 2, -1.0, False),
    ]


def _evolution_file() -> str:
    def net(bias: float, weight: float) -> str:
        return (
            f'<Net Transferfunction="tanh" SynapseMode="conventional" OutputPerformance="0" SystemPerformance="0">'
            f'<Neuron Bias="0" Layer="input" Process="dynamic"> </Neuron>'
            f'<Neuron Bias="{bias}" Layer="output" Process="dynamic"><Synapse Source="0" Strength="{weight}" '
            f'Process="dynamic"/></Neuron></Net>'
        )

    generations = []
    fitness = [[(1.0, 11), (2.5, 12), (0.5, 13)], [(2.5, 12), (3.75, 21), (3.0, 22)]]
    for g, individuals in enumerate(fitness):
        objects = "".join(
            f'<EvoObject Index="{k}" OutPerf="{f + 1}" SysPerf="{f}" Age="{g}" PIN="{pin}" ParentsPIN="1">'
            f"{net(f / 10, pin)}</EvoObject>"
            for k, (f, pin) in enumerate(individuals)
        )
        generations.append(
            f'<Generation Index="{g}"><Population Name="pop1" Index="0"><Comment> run </Comment>'
            f"{objects}</Population></Generation>"
        )
    return (
        '<?xml version="1.0" encoding="LATIN1"?>\n<!DOCTYPE Evolution [\n<!ELEMENT Evolution (Generation+)>\n'
        "<!ATTLIST Generation Index CDATA #REQUIRED>\n]>\n<Evolution>\n" + "\n".join(generations) + "\n</Evolution>\n"
    )


def test_an_isee_evolution_file_gives_its_best_individual(tmp_path):
    path = tmp_path / "run.xml"
    path.write_bytes(_evolution_file().encode("latin-1"))
    best = load_network(path)
    assert best.meta["isee"] == {
        "generation": 1,
        "population": "pop1",
        "index": 1,
        "system_fitness": 3.75,
        "raw_fitness": 4.75,
        "pin": 21,
    }
    assert best.synapses[0].weight == 21.0 and best.neurons[1].bias == 0.375 and best.name == "run-gen1-pop1-1"
    assert load_network(path, "rank:2").meta["isee"]["pin"] == 22  # K-th best of the last generation
    assert load_network(path, "id:13").meta["isee"]["system_fitness"] == 0.5
    assert [ind.pin for ind in evosun_xml.read_evolution(path)] == [11, 12, 13, 12, 21, 22]
    assert resolve_network(str(path)).to_dict() == best.to_dict()
    with pytest.raises(FormatError, match="ranks 1 to 3"):
        load_network(path, "rank:4")
    with pytest.raises(FormatError, match="PIN=99"):
        load_network(path, "id:99")


def test_individuals_of_different_populations_get_different_names(tmp_path):
    text = _evolution_file().replace('<Population Name="pop1" Index="0">', '<Population Name="Martin" Index="0">')
    martin = re.search(r'<Population Name="Martin".*?</Population>', text).group()
    path = tmp_path / "STEM.xml"
    tine = martin.replace('"Martin" Index="0"', '"Tine" Index="1"')
    path.write_bytes(text.replace(martin, martin + tine).encode("latin-1"))
    names = [ind.module.name for ind in evosun_xml.read_evolution(path) if ind.generation == 0 and ind.index == 1]
    assert names == ["STEM-gen0-Martin-1", "STEM-gen0-Tine-1"]


# --- refusing malformed files --------------------------------------------------------------------

GOOD_NET = (
    '<Net Transferfunction="tanh" SynapseMode="conventional">\n'
    '  <Neuron Bias="0" Layer="input" Process="dynamic">\n  </Neuron>\n'
    '  <Neuron Bias="0.5" Layer="output" Process="dynamic">\n'
    '    <Synapse Source="0" Strength="1.5" Process="dynamic"/>\n  </Neuron>\n</Net>\n'
)

BAD_XML = [
    (GOOD_NET.replace("</Net>", ""), "not well-formed XML (line 8, column 1: no element found)"),
    (GOOD_NET.replace('<Neuron Bias="0.5"', '<Neuron Bias="0.5" Bias="1"'), "not well-formed XML (line 4"),
    ("<Network/>", "line 1: <Network> is not EvoSun XML"),
    (GOOD_NET.replace('Bias="0.5" ', ""), "line 4: <Neuron> has no Bias attribute"),
    (GOOD_NET.replace('Bias="0.5"', 'Bias="half"'), "line 4: <Neuron>: Bias='half' is not a number"),
    (GOOD_NET.replace('Strength="1.5"', 'Strength="1_000"'), "line 5: <Synapse>: Strength='1_000' is not a number"),
    (GOOD_NET.replace('Strength="1.5"', 'Strength="inf"'), "line 5: <Synapse>: Strength='inf' is not a number"),
    (GOOD_NET.replace('Strength="1.5"', 'Strength="\u0661"'), "Strength='\u0661' is not a number"),  # Arabic-Indic 1
    (GOOD_NET.replace('Strength="1.5"', 'Strength="NaN"'), "line 5: <Synapse>: Strength='NaN' is not a finite number"),
    (GOOD_NET.replace('Source="0"', 'Source="2"'), "line 5: <Synapse>: Source=2 but the net has only 2 neurons"),
    (GOOD_NET.replace('Source="0"', 'Source="-1"'), "Source='-1' is not a non-negative integer"),
    (GOOD_NET.replace('Layer="output"', 'Layer="motor"'), "line 4: <Neuron>: Layer='motor'"),
    (GOOD_NET.replace('Layer="output"', 'Layer="read-buffer"'), "read-buffer neurons are not supported"),
    (GOOD_NET.replace('Process="dynamic"/>', 'Process="frozen"/>'), "line 5: <Synapse>: Process='frozen'"),
    (GOOD_NET.replace('"tanh"', '"sigm"'), "line 1: <Net>: Transferfunction='sigm'; ens3 runs tanh networks only"),
    (GOOD_NET.replace('"conventional"', '"dynamic"'), "SynapseMode='dynamic'"),
    (
        GOOD_NET.replace(
            '  </Neuron>\n  <Neuron Bias="0.5"',
            '    <Synapse Source="1" Strength="1" Process="dynamic"/>\n  </Neuron>\n  <Neuron Bias="0.5"',
        ),
        "synapse into input neuron",
    ),
    (
        GOOD_NET.replace(
            '<Synapse Source="0" Strength="1.5" Process="dynamic"/>',
            '<Synapse Source="0" Strength="1.5" Process="dynamic"/><Synapse Source="0" Strength="1" '
            'Process="dynamic"/>',
        ),
        "a second synapse from neuron 0",
    ),
    (
        '<?xml version="1.0"?>\n<!DOCTYPE Net [\n<!ENTITY a "aaaa">\n]>\n<Net/>',
        "line 3: the document declares the entity 'a'",
    ),
    ('<Net Transferfunction="tanh" SynapseMode="conventional"></Net>', "line 1: <Net> holds no <Neuron>"),
    (
        '<Evolution><Generation Index="0"><Population Name="p" Index="0"><EvoObject Index="0">'
        + GOOD_NET
        + "</EvoObject></Population></Generation></Evolution>",
        "line 1: <EvoObject> has no SysPerf attribute",
    ),
    ("", "not well-formed XML (line 1, column 1: no element found)"),
]


@pytest.mark.parametrize("text, message", BAD_XML)
def test_malformed_evosun_xml_is_refused_naming_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.xml"
    path.write_text(text)
    with pytest.raises(FormatError) as caught:
        load_network(path)
    assert str(caught.value).startswith(f"{path}: ") and message in str(caught.value), str(caught.value)


GOOD_ONN = nerd_onn.to_xml(load_module("simple-auditory"))

BAD_ONN = [
    (GOOD_ONN.replace("NERD XML V1.0", "NERD XML V2.0"), "version='NERD XML V2.0'; expected \"NERD XML V1.0\""),
    (GOOD_ONN.replace('<neuron id="1"', '<neuron id="x"'), "<neuron>: id='x' is not a non-negative integer"),
    (GOOD_ONN.replace('<synapse source="0"', '<synapse source="5"'), "names source neuron 5, which the net lacks"),
    (
        GOOD_ONN.replace(
            '<prop name="TYPE_OUTPUT" value=""/>', '<prop name="TYPE_OUTPUT" value=""/><prop name="TYPE_INPUT"/>'
        ),
        "tagged both TYPE_INPUT and TYPE_OUTPUT",
    ),
    (
        GOOD_ONN.replace('<defaultTransferFunction name="tanh"/>', '<defaultTransferFunction name="ramp"/>').replace(
            '<transferFunction name="tanh"/>', ""
        ),
        "transfer function 'ramp'; ens3 runs tanh only",
    ),
    (
        GOOD_ONN.replace('<activationFunction name="AdditiveTD"/>', '<activationFunction name="SignalGenerator"/>', 1),
        "activation function 'SignalGenerator'",
    ),
    (
        GOOD_ONN.replace(
            '<synapseFunction name="SimpleUpdateFunction"/>', '<synapse source="0" strength="1" id="77"/>', 1
        ),
        "a synapse ending on a synapse",
    ),
    (GOOD_ONN.replace('strength="2.45"', 'strength="2.45" enabled="false"'), "a disabled synapse"),
    (
        GOOD_ONN.replace(
            '<prop name="TYPE_OUTPUT" value=""/>',
            '<prop name="TYPE_OUTPUT" value=""/><prop name="ens3.decay" value="lots"/>',
        ),
        "property ens3.decay='lots' is not a finite number",
    ),
    (GOOD_ONN.replace('<neuron id="0" bias="0.0"', '<neuron id="0" bias="0.3"'), "bias on an input neuron"),
    ("<net version='NERD XML V1.0'><neuron", "not well-formed XML (line 1"),
]


@pytest.mark.parametrize("text, message", BAD_ONN)
def test_malformed_nerd_onn_is_refused_naming_the_problem(tmp_path, text, message):
    path = tmp_path / "bad.onn"
    path.write_text(text)
    with pytest.raises(FormatError) as caught:
        load_network(path)
    assert str(caught.value).startswith(f"{path}: ") and message in str(caught.value), str(caught.value)


@pytest.mark.parametrize(
    "text, value",
    [(" 1.5 ", 1.5), ("1.5d", 1.5), ("-2F", -2.0), ("1.E-4", 1e-4), (".5", 0.5), ("0x1.8p1", 3.0), ("+0X1P-2d", 0.25)],
)
def test_numbers_read_as_javas_parse_double_reads_them(text, value):
    assert evosun_xml.from_text(GOOD_NET.replace('Strength="1.5"', f'Strength="{text}"')).synapses[0].weight == value


def test_a_network_file_is_recognised_by_content_when_its_suffix_says_nothing(tmp_path):
    module = load_module("so2-oscillator")
    for fmt in ("json", "evosun-xml", "nerd-onn"):
        path = tmp_path / f"{fmt}.net"
        export(module, fmt, path)
        assert load_network(path).to_dict() == module.to_dict()


def test_nerd_export_refuses_a_label_xml_cannot_hold_and_evosun_keeps_it(tmp_path):
    module = NeuroModule((Neuron(0, "input", label="bell\x07"), Neuron(1, "output")), (Synapse(0, 1, 1.0),))
    with pytest.raises(FormatError, match=r"the label of neuron 0 'bell\\x07' holds the character '\\x07'"):
        export(module, "nerd-onn", tmp_path / "n.onn")
    assert evosun_xml.from_text(evosun_xml.to_xml(module)).neurons[0].label == "bell\x07"


def test_decay_in_a_nerd_file_is_kept_but_the_export_warns(tmp_path):
    module = NeuroModule((Neuron(0, "input"), Neuron(1, "output", decay=0.5, label="leaky")), (Synapse(0, 1, 1.0),))
    with pytest.warns(LossWarning, match="the decay of leaky is kept"):
        export(module, "nerd-onn", tmp_path / "n.onn")
    assert load_network(tmp_path / "n.onn").neurons[1].decay == 0.5


# --- drawings ------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", module_names())
def test_a_drawing_for_every_library_module(tmp_path, name):
    module = load_module(name)
    png = drawing.draw(module, tmp_path / f"{name}.png", renderer="matplotlib")
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 15_000
    svg = drawing.draw(module, tmp_path / f"{name}.svg", renderer="matplotlib").read_text()
    assert "<svg" in svg and svg.count("<path") > len(module.synapses)
    dot = drawing.to_dot(module)
    assert "rankdir=BT" in dot  # inputs at the bottom, outputs at the top
    for n in module.neurons:
        assert re.search(rf"\bn{n.id} \[label=\"{re.escape(module.labels()[module.index_of(n.id)])}", dot)
    for s in module.synapses:
        edge = re.search(rf"\bn{s.source} -> n{s.target} \[x?label=\"([^\"]+)\"[^\]]*arrowhead=(\w+)", dot)
        assert edge, (s, dot)
        assert float(edge.group(1)) == pytest.approx(s.weight, rel=1e-3)
        assert edge.group(2) == ("dot" if s.weight < 0 else "normal")  # inhibitory vs excitatory
    if module.hidden:
        assert dot.index("rank=min") < dot.index("rank=same") < dot.index("rank=max")


def test_dot_marks_biases_loops_and_fixed_elements():
    module = NeuroModule(
        (Neuron(0, "input", label="x"), Neuron(1, "output", bias=-0.1, decay=0.25, label="y", fixed=True)),
        (Synapse(0, 1, 1.0), Synapse(1, 1, -2.45, fixed=True)),
    )
    dot = drawing.to_dot(module)
    assert 'n1 [label="y\\nb=-0.1\\nκ=0.25", fillcolor="#fff3cf", peripheries=2]' in dot
    assert re.search(r'n1 -> n1 \[label="-2.45", color="#1f5fa8", [^\]]*arrowhead=dot, penwidth=2.4\]', dot)


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed")
@pytest.mark.parametrize("name", module_names())
def test_graphviz_renders_every_library_module_when_installed(tmp_path, name):
    png = drawing.draw(load_module(name), tmp_path / "g.png", renderer="graphviz")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5_000
    svg = drawing.draw(load_module(name), tmp_path / "g.svg", renderer="graphviz").read_text()
    assert "<svg" in svg and all(f">{label}<" in svg for label in load_module(name).labels())


def test_synapses_within_a_row_carry_their_weight_as_an_xlabel():
    module = random_module(13)
    dot = drawing.to_dot(module)
    row = {n.id: drawing._ROW[n.role] for n in module.neurons}
    lateral = [s for s in module.synapses if s.source != s.target and row[s.source] == row[s.target]]
    assert lateral
    for s in module.synapses:
        key = "xlabel" if s in lateral else "label"
        assert re.search(rf"\bn{s.source} -> n{s.target} \[{key}=", dot), (s, dot)


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed")
@pytest.mark.parametrize("seed", [13, 25, 41, 44, 55])  # those Graphviz 2.43 could not route with labels in a row
def test_graphviz_draws_networks_with_synapses_within_a_row(tmp_path, seed):
    svg = drawing.draw(random_module(seed), tmp_path / "g.svg", renderer="graphviz").read_text()
    assert "<svg" in svg


def _failing_dot(tmp_path, monkeypatch) -> None:
    fake = tmp_path / "dot"
    fake.write_text("#!/bin/sh\necho 'Error: in routesplines, illegal values of prev 1 and next 1' >&2\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setattr(drawing.shutil, "which", lambda name: str(fake) if name == "dot" else None)


def test_the_automatic_renderer_falls_back_to_matplotlib_when_graphviz_fails(tmp_path, monkeypatch):
    _failing_dot(tmp_path, monkeypatch)
    module = load_module("simple-auditory")
    with pytest.warns(drawing.RendererWarning, match="Graphviz could not draw simple-auditory: Error: in routesplines"):
        png = drawing.draw(module, tmp_path / "a.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(Ens3Error, match="illegal values of prev 1"):
        drawing.draw(module, tmp_path / "b.png", renderer="graphviz")
    assert not (tmp_path / "b.png").exists()
    result = invoke("export", "simple-auditory", "-o", tmp_path / "c.svg")
    assert result.exit_code == 0 and result.stdout.strip() == str(tmp_path / "c.svg"), result.stderr
    assert result.stderr.splitlines() == [
        (
            "warning: Graphviz could not draw simple-auditory: Error: in routesplines, illegal values of prev 1 "
            "and next 1; "
            "drawn with matplotlib instead"
        )
    ]
    assert "<svg" in (tmp_path / "c.svg").read_text()


def test_every_format_is_registered_with_its_suffix():
    assert list(FORMATS) == ["json", "evosun-xml", "nerd-onn", "c", "python", "dot", "svg", "png"]
    assert [
        format_for_suffix(f"x{s}") for s in (".json", ".xml", ".onn", ".c", ".py", ".dot", ".svg", ".png", ".txt")
    ] == ["json", "evosun-xml", "nerd-onn", "c", "python", "dot", "svg", "png", None]


# --- command line --------------------------------------------------------------------------------


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


def assert_user_error(result, message: str) -> None:
    assert result.exit_code == 2, (result.exit_code, result.output)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], result.stderr
    assert "Traceback" not in result.output


@pytest.mark.skipif(GCC is None, reason="needs gcc")
def test_cli_exports_c_as_a_pair_that_compiles(tmp_path):
    (tmp_path / "out").mkdir()
    result = invoke("export", "simple-auditory", "--format", "c", "-o", tmp_path / "out" / "net.c")
    assert result.exit_code == 0, result.stderr
    assert result.stdout.split() == [str(tmp_path / "out" / "net.c"), str(tmp_path / "out" / "net.h")]
    header = (tmp_path / "out" / "net.h").read_text()
    assert (
        "#define ENS3_NET_N_INPUTS 1" in header
        and "void ens3_net_step(ens3_net_state *s, const double *inputs" in header
    )
    subprocess.run([GCC, *STRICT, "-c", "net.c"], check=True, cwd=tmp_path / "out")
    result = invoke("export", "advanced-auditory", "--format", "c", "--prefix", "audio", "-o", tmp_path / "a.c")
    assert result.exit_code == 0 and "void audio_step(audio_state *s" in (tmp_path / "a.h").read_text()
    assert_user_error(
        invoke("export", "simple-auditory", "--format", "c", "--prefix", "my-net", "-o", tmp_path / "b.c"),
        "--prefix 'my-net': use a C identifier",
    )
    assert_user_error(
        invoke("export", "simple-auditory", "--format", "c", "--prefix", "_Net", "-o", tmp_path / "b.c"),
        "starting with a letter",
    )


def test_cli_exports_a_whole_controller_as_c_by_default_and_names_the_controllers(tmp_path):
    result = invoke("export", "behavior-fusion-wd02", "-o", tmp_path / "zz")
    assert result.exit_code == 0, result.stderr
    assert result.stdout.split() == [str(tmp_path / "zz.c"), str(tmp_path / "zz.h")]
    assert_user_error(invoke("export", "behavior-fusion-wd02", "-o", tmp_path / "zz.json"), "exports only as C")
    result = invoke("export", "behavior-fusion-wd03", "-o", tmp_path / "yy")
    assert_user_error(result, "the library has: advanced-auditory")
    assert "behavior-fusion-wd02, behavior-fusion-wd06" in result.stderr and not (tmp_path / "yy").exists()


def test_cli_runs_xml_and_onn_networks_like_their_json(tmp_path):
    inputs = tmp_path / "x.npy"
    np.save(inputs, random_inputs(1, 1, 3000)[:, 0])
    outs = {}
    for fmt, suffix in (("json", "json"), ("evosun-xml", "xml"), ("nerd-onn", "onn")):
        net = tmp_path / f"net.{suffix}"
        result = invoke("export", "advanced-auditory", "--format", fmt, "-o", net)
        assert result.exit_code == 0 and result.stdout.strip() == str(net), result.stderr
        out = tmp_path / f"{suffix}.npy"
        result = invoke("run", net, "--inputs", inputs, "--out", out)
        assert result.exit_code == 0, result.stderr
        assert "advanced-auditory: 3000 steps" in result.stdout
        outs[suffix] = np.load(out)
    np.testing.assert_array_equal(outs["xml"], outs["json"])
    np.testing.assert_array_equal(outs["onn"], outs["json"])


def test_cli_infers_the_format_from_the_suffix_and_draws(tmp_path):
    for suffix, check in (
        (".xml", lambda p: p.read_text().count("<Neuron ") == 3),
        (".onn", lambda p: 'version="NERD XML V1.0"' in p.read_text()),
        (".py", lambda p: "def step(state, inputs, outputs=None):" in p.read_text()),
        (".dot", lambda p: p.read_text().startswith('digraph "advanced-auditory"')),
        (".svg", lambda p: "<svg" in p.read_text()),
        (".png", lambda p: p.read_bytes()[:4] == b"\x89PNG"),
        (".txt", lambda p: json.loads(p.read_text())["format"] == "ens3.neuromodule/1"),
    ):
        path = tmp_path / f"net{suffix}"
        result = invoke("export", "advanced-auditory", "-o", path)
        assert result.exit_code == 0, result.stderr
        assert check(path), suffix
    result = invoke("export", tmp_path / "net.xml", "--format", "png", "-o", tmp_path / "from-xml.png")
    assert result.exit_code == 0 and (tmp_path / "from-xml.png").stat().st_size > 10_000


def test_cli_takes_the_best_of_an_isee_evolution_file(tmp_path):
    run = tmp_path / "run.xml"
    run.write_bytes(_evolution_file().encode("latin-1"))
    result = invoke("export", run, "-o", tmp_path / "best.json")
    assert result.exit_code == 0, result.stderr
    assert NeuroModule.load(tmp_path / "best.json").meta["isee"]["pin"] == 21
    result = invoke("export", run, "--individual", "rank:3", "-o", tmp_path / "third.onn")
    assert result.exit_code == 0 and load_network(tmp_path / "third.onn").meta["isee"]["pin"] == 12
    (tmp_path / "x.csv").write_text("x\n0.5\n-0.5\n")
    result = invoke("run", run, "--inputs", tmp_path / "x.csv", "--rate", "100")
    assert result.exit_code == 0 and "run-gen1-pop1-1: 2 steps" in result.stdout
    assert_user_error(
        invoke("export", "simple-auditory", "--individual", "rank:2", "-o", tmp_path / "n.json"),
        "--individual rank:2 needs a checkpoint, a run directory or an ISEE <Evolution> file",
    )


def test_cli_refuses_malformed_files_in_one_line(tmp_path):
    bad = tmp_path / "bad.xml"
    bad.write_text(GOOD_NET.replace('Strength="1.5"', 'Strength="strong"'))
    (tmp_path / "x.csv").write_text("x\n0.5\n")
    assert_user_error(
        invoke("run", bad, "--inputs", tmp_path / "x.csv"), "line 5: <Synapse>: Strength='strong' is not a number"
    )
    assert_user_error(invoke("export", bad, "--format", "c", "-o", tmp_path / "n.c"), "is not a number")
    assert_user_error(invoke("export", tmp_path / "missing.onn", "-o", tmp_path / "n.json"), "no such network file")


def test_cli_warns_what_nerd_cannot_run(tmp_path):
    leaky = tmp_path / "leaky.json"
    NeuroModule((Neuron(0, "input"), Neuron(1, "output", decay=0.5, label="O1")), (Synapse(0, 1, 1.0),)).save(leaky)
    result = invoke("export", leaky, "-o", tmp_path / "leaky.onn")
    assert result.exit_code == 0
    assert result.stderr.startswith(
        "warning: NERD's AdditiveTD neurons have no decay: the decay of O1"
    ) and result.stdout.strip().endswith("leaky.onn")


def test_cli_exports_an_evolved_individual_from_a_run_directory(tmp_path):
    from ens3.checkpoint import load_checkpoint

    run = tmp_path / "run"
    result = invoke(
        "evolve",
        "auditory-lowpass",
        "--generations",
        "2",
        "--seed",
        "3",
        "--out",
        run,
        "--population",
        "6",
        "--set",
        "evaluation_steps=600",
        "--quiet",
    )
    assert result.exit_code == 0, result.stderr
    best = load_checkpoint(run / "checkpoint.h5").best.to_module(0)
    result = invoke("export", run, "--individual", "best", "-o", tmp_path / "best.xml")
    assert result.exit_code == 0, result.stderr
    back = load_network(tmp_path / "best.xml")
    assert back.neurons == best.neurons and back.synapses == best.synapses
    result = invoke("export", run, "--individual", "rank:1", "--format", "python", "-o", tmp_path / "ctrl.py")
    assert result.exit_code == 0 and (tmp_path / "ctrl.py").read_text().count("def step(") == 1
