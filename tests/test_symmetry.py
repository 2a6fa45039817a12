"""``symmetric``: networks kept left–right symmetric by mirroring the first side after V."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from click.testing import CliRunner

from ens3 import Evolution, NeuroModule, Neuron, Synapse
from ens3.cli import main
from ens3.errors import ParameterError
from ens3.params import Params
from ens3.population import Population
from ens3.streams import run_key
from ens3.task import task_params
from ens3.variation import mirror_slots, mutate, symmetrize
from tasks import get_task

ALL = dict(
    p_weight=0.5,
    p_bias=0.5,
    p_insert_synapse=0.3,
    p_insert_neuron=0.3,
    p_delete_synapse=0.1,
    p_delete_neuron=0.1,
    connectivity=0.7,
    decay=True,
    p_decay=0.5,
)


def empty(k: int = 2, m: int = 2) -> NeuroModule:
    return NeuroModule(
        tuple(Neuron(i, "input") for i in range(k)) + tuple(Neuron(k + j, "output") for j in range(m)), ()
    )


def mirrored(population: Population) -> Population:
    """``population`` with every network replaced by its mirror image."""
    m = mirror_slots(population.n_inputs, population.n_outputs, population.labels)
    image = population.take(np.arange(len(population)))
    for name in ("alive", "bias", "decay", "neuron_fixed"):
        setattr(image, name, getattr(population, name)[:, m])
    for name in ("weights", "connected", "synapse_fixed"):
        setattr(image, name, getattr(population, name)[:, m[:, None], m[None, :]])
    return image


def assert_symmetric(population: Population) -> None:
    image = mirrored(population)
    for name in ("alive", "bias", "decay", "neuron_fixed", "weights", "connected", "synapse_fixed"):
        np.testing.assert_array_equal(getattr(population, name), getattr(image, name), err_msg=name)
    ends = population.alive[:, :, None] & population.alive[:, None, :]
    assert not (population.connected & ~ends).any(), "a synapse from or to a neuron that is not there"


def grown(params: Params, generations: int = 6, copies: int = 30, k: int = 2, m: int = 2) -> list[Population]:
    """``copies`` networks mutated again and again from the empty one, with and without ``symmetric``."""
    runs = []
    for symmetric in (False, True):
        population = Population.from_module(empty(k, m), copies, max_hidden=params.max_hidden)
        for g in range(generations):
            population.ids = np.arange(copies) + 1000 * g
            mutate(population, params.replace(symmetric=symmetric), run_key(3))
        runs.append(population)
    return runs


@pytest.mark.parametrize(
    ("k", "m", "capacity", "expected"),
    [
        (2, 2, 6, [1, 0, 3, 2, 5, 4]),
        (3, 1, 7, [2, 1, 0, 3, 5, 4, 6]),  # the middle input and an odd last hidden slot mirror themselves
        (1, 2, 3, [0, 2, 1]),
    ],
)
def test_the_mirror_reverses_inputs_and_outputs_and_pairs_the_hidden_slots(k, m, capacity, expected):
    labels = Population.from_module(empty(k, m), 1, max_hidden=capacity - k - m).labels
    slots = mirror_slots(k, m, labels)
    assert slots.tolist() == expected
    assert (slots[slots] == np.arange(capacity)).all()  # an involution


def test_hidden_neurons_named_for_their_side_mirror_each_other():
    """The book's names: O1R ↔ O1L, H1R ↔ H1L wherever they sit; the other hidden slots pair in order."""
    labels = ["I1", "I2", "O1", "O2", "O1R", "H1R", "O1L", "H1L", "H5", "VR", "H7"]
    assert mirror_slots(2, 2, labels).tolist() == [1, 0, 3, 2, 6, 7, 4, 5, 9, 8, 10]  # VR has no VL: in order


def test_sound_tropism_evolves_a_mirrored_direction_stage_with_its_filters_fixed():
    """``sound-tropism-wd02``'s fixed filters sit in the hidden slots as O1R, H1R, O1L, H1L: mirrored by name."""
    task = get_task("sound-tropism-wd02")
    params = task_params(task, {"symmetric": True})
    population = Population.from_module(task.start, 12, max_hidden=params.max_hidden)
    symmetrize(population)
    start = population.take(np.arange(len(population)))
    mutate(population, params.replace(p_weight=0.8, p_bias=0.8), run_key(3))
    assert_symmetric(population)
    assert (population.weights != start.weights).any()
    for fixed, name in ((start.neuron_fixed, "bias"), (start.synapse_fixed, "weights")):
        np.testing.assert_array_equal(getattr(population, name)[fixed], getattr(start, name)[fixed])


@pytest.mark.parametrize(("k", "m", "max_hidden"), [(2, 2, 4), (3, 2, 3)])
def test_every_mutated_network_is_its_own_mirror_image(k, m, max_hidden):
    free, symmetric = grown(Params(**ALL, max_hidden=max_hidden), k=k, m=m)
    assert_symmetric(symmetric)
    assert symmetric.connected.sum() > 100 and symmetric.alive[:, k + m :].sum() > 10  # it grew
    with pytest.raises(AssertionError):
        assert_symmetric(free)


def test_the_first_side_carries_the_mutations_the_mirror_follows():
    """One generation: the first side (lower slot, lower (target, source) pair) is mutated exactly as
    without ``symmetric``, and the second side is its copy."""
    params = Params(**ALL, max_hidden=2)
    free, symmetric = grown(params, generations=1)
    m = mirror_slots(2, 2, symmetric.labels)
    slot = np.arange(6)
    first = m >= slot
    pairs = (m[:, None] > slot[:, None]) | ((m[:, None] == slot[:, None]) & (m[None, :] >= slot[None, :]))
    for name in ("alive", "bias", "decay"):
        np.testing.assert_array_equal(getattr(symmetric, name)[:, first], getattr(free, name)[:, first])
    kept = pairs & symmetric.alive[:, :, None] & symmetric.alive[:, None, :]  # not removed with a neuron
    for name in ("connected", "weights"):
        np.testing.assert_array_equal(getattr(symmetric, name)[kept], getattr(free, name)[kept])
    assert (free.weights != symmetric.weights).any()


def test_a_synapse_between_the_sides_goes_with_the_neuron_the_mirror_removes():
    """H2 alive without H1, wired O1 ← H2 (the first side of that synapse pair): the mirror removes H2, and the
    synapse with it."""
    module = NeuroModule(
        (*empty().neurons, Neuron(4, "hidden"), Neuron(5, "hidden")),
        (Synapse(1, 4, 0.5), Synapse(4, 3, 2.0), Synapse(0, 5, 0.5), Synapse(5, 2, 2.0)),
    )
    population = Population.from_module(module, 2, max_hidden=2)
    population.alive[:, 4] = False  # H1 gone with its synapses, as a deletion on the first side leaves it
    population.connected[:, 4, :] = population.connected[:, :, 4] = False
    assert population.connected[0, 2, 5]  # O1 <- H2
    symmetrize(population)
    assert_symmetric(population)
    assert not population.alive[:, 4:].any() and not population.connected.any()


def test_symmetrize_refuses_to_change_a_fixed_part_and_changes_nothing():
    lopsided = NeuroModule((*empty().neurons,), (Synapse(0, 2, 1.5, fixed=True),))  # I1 -> O1 fixed, not I2 -> O2
    population = Population.from_module(lopsided, 3, max_hidden=2)
    before = population.weights.copy()
    with pytest.raises(ParameterError, match=r"fixed synapse O1 ← I1: its mirror image O2 ← I2 is not fixed"):
        symmetrize(population)
    np.testing.assert_array_equal(population.weights, before)
    both = NeuroModule((*empty().neurons,), (Synapse(0, 2, 1.5, fixed=True), Synapse(1, 3, 1.5, fixed=True)))
    population = Population.from_module(both, 3, max_hidden=2)
    symmetrize(population)
    assert_symmetric(population)


def test_a_symmetric_run_mirrors_its_first_generation_and_every_later_one():
    task = get_task("sound-direction")  # two inputs, two outputs; started with one side's synapse only
    lopsided = dataclasses.replace(task, start=NeuroModule((*empty().neurons,), (Synapse(0, 2, 1.0),)))
    run = Evolution(lopsided, task_params(task, {"population": 10, "symmetric": True}), seed=4)
    assert_symmetric(run.population)
    assert run.population.weights[0, 3, 1] == 1.0  # O2 <- I2 mirrors O1 <- I1
    run.run(5)
    assert_symmetric(run.population)
    assert run.history["best_synapses"][-1] > 0


def test_turning_symmetric_on_during_a_run_is_refused_where_a_fixed_part_would_change():
    task = get_task("sound-direction")
    lopsided = dataclasses.replace(task, start=NeuroModule((*empty().neurons,), (Synapse(0, 2, 1.0, fixed=True),)))
    run = Evolution(lopsided, task_params(task, {"population": 6}), seed=1)
    run.run(1)
    with pytest.raises(ParameterError, match="symmetric = true would change the fixed synapse"):
        run.set_params(run.params.replace(symmetric=True))
    assert not run.params.symmetric and run.param_log == []


def test_the_command_line_refuses_a_task_whose_fixed_parts_are_not_mirrored(tmp_path):
    out = tmp_path / "run"
    result = CliRunner().invoke(main, ["evolve", "locomotion-wd06", "--set", "symmetric=true", "--out", str(out)])
    assert result.exit_code == 2, result.output
    assert "symmetric = true would change the fixed synapse H1R ← O1" in result.output
    assert "set symmetric = false" in result.output
    assert not out.exists()
