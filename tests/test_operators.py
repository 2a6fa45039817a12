"""ENS³'s operators on small hand-made networks: variation (each operator alone) and selection."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from ens3 import NeuroModule, Neuron, Synapse
from ens3.params import Params
from ens3.population import Population
from ens3.selection import average_ranks, expected_offspring, ranking, select, select_generation
from ens3.streams import normal, poisson, run_key
from ens3.variation import _perturb, breed, mutate

NOTHING = dict(
    p_weight=0.0,
    p_bias=0.0,
    p_insert_synapse=0.0,
    p_insert_neuron=0.0,
    p_delete_synapse=0.0,
    p_delete_neuron=0.0,
    decay=False,
)


def network() -> NeuroModule:
    """I1, I2 -> H (fixed bias) -> O, with one fixed synapse and one fixed hidden neuron."""
    return NeuroModule(
        (
            Neuron(0, "input"),
            Neuron(1, "input"),
            Neuron(2, "output", bias=0.5),
            Neuron(3, "hidden", bias=-0.2),
            Neuron(4, "hidden", bias=0.3, fixed=True),
        ),
        (
            Synapse(0, 3, 1.0),
            Synapse(1, 3, -1.0, fixed=True),
            Synapse(3, 2, 2.0),
            Synapse(2, 2, 0.5),
            Synapse(4, 2, 0.7),
            Synapse(0, 4, 0.4),
        ),
    )


def mutated(copies: int = 20, module: NeuroModule | None = None, **rates) -> tuple[Population, Population]:
    before = Population.from_module(module or network(), copies, max_hidden=rates.pop("max_hidden", 5))
    after = before.take(np.arange(copies))
    after.ids = np.arange(100, 100 + copies)
    mutate(after, Params(**{**NOTHING, **rates}), run_key(7))
    return before, after


def test_nothing_happens_with_all_rates_zero():
    before, after = mutated()
    for name in ("alive", "bias", "decay", "weights", "connected", "neuron_fixed", "synapse_fixed"):
        np.testing.assert_array_equal(getattr(after, name), getattr(before, name), err_msg=name)


def test_weight_change_touches_every_non_fixed_synapse_and_no_fixed_one():
    before, after = mutated(p_weight=1.0)
    changed = after.weights != before.weights
    free = before.connected & ~before.synapse_fixed
    assert changed[:, free[0]].all()
    assert not changed[:, before.synapse_fixed[0]].any()
    assert not changed[:, ~before.connected[0]].any()
    np.testing.assert_array_equal(after.connected, before.connected)


def test_weight_change_at_the_limit_moves_toward_zero_by_delta():
    state = np.array([12345], dtype=np.uint64)
    for _ in range(200):
        probe = state.copy()
        delta = 3.0 * normal(probe)
        value = 1.5
        new = _perturb(value, 3.0, 2.0, state)
        if abs(value + delta) >= 2.0:
            assert new == pytest.approx(min(max(value - abs(delta), -2.0), 2.0))
        else:
            assert new == pytest.approx(value + delta)
        assert abs(new) <= 2.0


def test_bias_change_skips_inputs_and_fixed_neurons():
    before, after = mutated(p_bias=1.0)
    changed = after.bias != before.bias
    assert not changed[:, :2].any()  # inputs
    assert not changed[:, 4].any()  # slot 4 is the fixed hidden neuron (hidden neurons follow in file order)
    assert changed[:, [2, 3]].all()  # the output and the free hidden neuron
    assert after.labels[2:5] == ["O1", "H1", "H2"] and before.neuron_fixed[0, 4]


def test_decay_change_only_when_decay_is_on_and_stays_in_0_1():
    _, off = mutated(p_decay=1.0, sigma_decay=5.0)
    assert not off.decay.any()
    _, on = mutated(decay=True, p_decay=1.0, sigma_decay=5.0)
    assert (on.decay[:, [2, 3]] != 0).any() and not on.decay[:, [0, 1, 4]].any()
    assert ((on.decay >= 0) & (on.decay <= 1)).all()


def test_insert_synapses_fills_every_allowed_pair():
    before, after = mutated(p_insert_synapse=1.0)
    alive = before.alive[0]
    for i in range(before.capacity):
        for j in range(before.capacity):
            allowed = (
                alive[i] and alive[j] and i >= 2 and not before.neuron_fixed[0, i] and not before.neuron_fixed[0, j]
            )
            if allowed:
                assert after.connected[:, i, j].all(), (i, j)
            else:
                np.testing.assert_array_equal(after.connected[:, i, j], before.connected[:, i, j])
    assert not after.connected[:, :2, :].any()  # nothing into an input, self-connections included above


def test_insert_neurons_up_to_max_hidden_and_drops_unconnected_ones():
    _, after = mutated(p_insert_neuron=1.0, connectivity=1.0, max_hidden=4)
    assert (after.n_hidden == 4).all()  # 2 before, 2 inserted, then max_hidden stops it
    new = after.alive[:, 5:]
    assert new.sum() == 2 * len(after)
    slots = np.flatnonzero(after.alive[0, 5:]) + 5
    for h in slots:  # connectivity 1: from every non-fixed neuron there before, to every such non-input one
        assert after.connected[0, h, [0, 1, 2, 3]].all() and not after.connected[0, h, 4]
        assert after.connected[0, [2, 3], h].all() and not after.connected[0, 4, h]
        assert not after.connected[0, h, slots].any() and not after.connected[0, slots, h].any()  # ISEE's insNeu:
        assert after.bias[0, h] == 0.0  # no self-connection at birth, no synapse between two new neurons
    _, none = mutated(p_insert_neuron=1.0, connectivity=0.0)
    assert (none.n_hidden == 2).all()  # a new neuron without connections is removed again


def test_delete_synapses_keeps_fixed_ones_and_those_of_fixed_neurons():
    before, after = mutated(p_delete_synapse=1.0)
    fixed = before.neuron_fixed[:, :, None] | before.neuron_fixed[:, None, :]  # (target, source): either end
    assert (before.connected & fixed & ~before.synapse_fixed).any()  # the case is there to be kept
    np.testing.assert_array_equal(after.connected, before.connected & (before.synapse_fixed | fixed))


def test_delete_neurons_spares_fixed_neurons_and_neurons_with_fixed_synapses():
    module = network().with_(
        neurons=network().neurons + (Neuron(5, "hidden"),),
        synapses=network().synapses + (Synapse(5, 2, 1.0), Synapse(0, 5, 1.0)),
    )
    _, after = mutated(module=module, p_delete_neuron=1.0)
    assert after.alive[:, 4].all()  # the fixed neuron
    assert after.alive[:, 3].all()  # H1: it carries the fixed synapse I2 -> H1
    assert not after.alive[:, 5].any() and not after.connected[:, 5, :].any() and not after.connected[:, :, 5].any()


def test_clean_up_removes_hidden_neurons_left_with_self_connections_only():
    module = network().with_(
        neurons=network().neurons + (Neuron(5, "hidden", bias=1.0),),
        synapses=network().synapses + (Synapse(5, 5, 1.0),),
    )
    _, after = mutated(module=module)
    assert not after.alive[:, 5].any() and not after.connected[:, 5, 5].any()
    assert after.alive[:, 3:5].all()


def test_mutation_depends_only_on_the_run_key_and_the_id():
    _, a = mutated(p_weight=0.5, p_insert_synapse=0.3, p_insert_neuron=0.3, p_delete_synapse=0.2)
    population = Population.from_module(network(), 20, 5)
    population.ids = np.arange(100, 120)
    reversed_order = population.take(np.arange(19, -1, -1))
    mutate(
        reversed_order,
        Params(
            **{**NOTHING, "p_weight": 0.5, "p_insert_synapse": 0.3, "p_insert_neuron": 0.3, "p_delete_synapse": 0.2}
        ),
        run_key(7),
    )
    np.testing.assert_array_equal(reversed_order.take(np.arange(19, -1, -1)).weights, a.weights)
    assert len({a.weights[k].tobytes() for k in range(20)}) == 20  # every id has its own stream


# --- reproduction and the population store -----------------------------------------------------------


def parents_with_offspring(offspring: list[int]) -> Population:
    parents = Population.from_module(network(), len(offspring), max_hidden=5)
    parents.ids = np.array([10, 4, 7, 30][: len(offspring)])
    parents.parent_ids = np.arange(len(offspring)) - 1
    parents.ages = np.array([0, 3, 1, 2][: len(offspring)])
    parents.offspring = np.array(offspring)
    parents.weights = parents.weights * np.arange(1, len(offspring) + 1)[:, None, None]  # tell them apart
    parents.raw_fitness = parents.system_fitness = np.arange(len(offspring), dtype=float)
    return parents


def test_reproduction_keeps_the_parents_older_then_their_copies_in_order():
    parents = parents_with_offspring([2, 1, 1, 3])
    everyone = breed(parents, Params(**NOTHING), run_key(7), first_id=100)
    assert len(everyone) == 4 + 7
    source = [0, 1, 2, 3, 0, 0, 1, 2, 3, 3, 3]
    np.testing.assert_array_equal(everyone.ids, [10, 4, 7, 30, 100, 101, 102, 103, 104, 105, 106])
    np.testing.assert_array_equal(everyone.parent_ids, [-1, 0, 1, 2, 10, 10, 4, 7, 30, 30, 30])
    np.testing.assert_array_equal(everyone.ages, [1, 4, 2, 3, 0, 0, 0, 0, 0, 0, 0])
    assert (everyone.offspring == 0).all()
    # the parents keep their last fitness (a Data Reader task's re-evaluation), the copies are unevaluated
    np.testing.assert_array_equal(everyone.raw_fitness[:4], parents.raw_fitness)
    np.testing.assert_array_equal(everyone.system_fitness[:4], parents.system_fitness)
    assert np.isnan(everyone.raw_fitness[4:]).all() and np.isnan(everyone.system_fitness[4:]).all()
    for name in ("alive", "bias", "decay", "neuron_fixed", "weights", "connected", "synapse_fixed"):
        np.testing.assert_array_equal(getattr(everyone, name), getattr(parents, name)[source], err_msg=name)
    assert parents.ages.tolist() == [0, 3, 1, 2]  # the parents themselves are left as they were


def test_reproducing_a_selected_generation_leaves_out_who_got_no_offspring():
    """The run loop breeds from the selected generation itself: an individual with n_i = 0 is not a parent."""
    selected = parents_with_offspring([2, 0, 1, 3])
    everyone = breed(selected, Params(**NOTHING), run_key(7), first_id=100)
    survivors = selected.survivors(selected.offspring)
    np.testing.assert_array_equal(everyone.ids, [10, 7, 30, 100, 101, 102, 103, 104, 105])
    for name in ("parent_ids", "ages", "weights", "connected", "raw_fitness"):
        np.testing.assert_array_equal(
            getattr(everyone, name),
            getattr(breed(survivors, Params(**NOTHING), run_key(7), first_id=100), name),
            err_msg=name,
        )


def test_take_and_survivors_copy_whole_individuals():
    parents = parents_with_offspring([1, 1, 1, 1])
    taken = parents.take([3, 0, 3])
    for name in ("ids", "ages", "raw_fitness", "weights", "connected"):
        np.testing.assert_array_equal(getattr(taken, name), getattr(parents, name)[[3, 0, 3]], err_msg=name)
    taken.weights[0, 0, 0] = 99.0
    assert parents.weights[3, 0, 0] != 99.0
    survivors = parents.survivors(np.array([0, 2, 0, 1]))
    np.testing.assert_array_equal(survivors.ids, [4, 30])
    np.testing.assert_array_equal(survivors.offspring, [2, 1])
    np.testing.assert_array_equal(survivors.weights, parents.weights[[1, 3]])


# --- selection ---------------------------------------------------------------------------------------


def test_expected_offspring_follows_the_isee_formula():
    f = np.array([3.0, 2.0, 0.5])
    sigma = np.std(f, ddof=1)
    by_hand = [math.exp(-0.55 * (3.0 - x) / sigma) for x in f]
    expected = [50 * v / sum(by_hand) for v in by_hand]
    np.testing.assert_allclose(expected_offspring(f, 50, 0.55), expected, rtol=1e-15)
    assert expected_offspring(f, 50, 0.55).sum() == pytest.approx(50)


def test_expected_offspring_with_sigma_zero_is_n_over_n():
    np.testing.assert_array_equal(expected_offspring(np.full(4, 1.5), 50, 0.55), np.full(4, 12.5))
    np.testing.assert_array_equal(expected_offspring(np.array([2.0]), 50, 0.55), [50.0])


@njit
def _poisson_draws(lam, n, seed):
    state = np.full(1, seed, dtype=np.uint64)
    return np.array([poisson(lam, state) for _ in range(n)])


@pytest.mark.parametrize("lam", [0.0, 0.4, 7.0, 75.0])
def test_poisson_counts_have_the_poisson_distribution(lam):
    """Mean, variance and P(0) of 40 000 draws, within 5 standard errors; 75 is drawn in parts of ≤ 30."""
    n = 40_000
    draws = _poisson_draws(lam, n, np.uint64(12345))
    assert draws.min() >= 0
    assert abs(draws.mean() - lam) <= 5 * math.sqrt(lam / n)
    assert abs(draws.var() - lam) <= 5 * math.sqrt((2 * lam**2 + lam) / n)
    p0 = math.exp(-lam)
    assert abs((draws == 0).mean() - p0) <= 5 * math.sqrt(p0 * (1 - p0) / n) + 1e-12
    np.testing.assert_array_equal(draws[:100], _poisson_draws(lam, 100, np.uint64(12345)))  # a seed is a stream


def test_average_ranks_are_scipys_ties_and_nan_included():
    from scipy.stats import rankdata

    rng = np.random.default_rng(4)
    for _ in range(200):
        f = rng.choice(
            [np.nan, -0.0, 0.0, 1.0, 2.5, -3.0, 7.0], size=int(rng.integers(1, 12)), p=[0.02] + [0.98 / 6] * 6
        )
        expected = rankdata(-f, method="average") - 1.0
        np.testing.assert_array_equal(average_ranks(f), expected if not np.isnan(f).any() else np.full(f.size, np.nan))


def test_rank_mode_is_invariant_to_fitness_scale():
    f = np.array([0.1, 5.0, 2.0, 2.0, -3.0])
    np.testing.assert_array_equal(average_ranks(f), [3.0, 0.0, 1.5, 1.5, 4.0])
    counts = [
        select(v, np.arange(5), target_size=50, pressure=1.0, keep_best=0, mode="rank", rng=np.random.default_rng(3))[0]
        for v in (f, 100 * f + 7)
    ]
    np.testing.assert_array_equal(*counts)


def test_poisson_counts_average_to_lambda_and_elitism_keeps_the_best():
    f = np.array([1.0, 0.0, 0.0, 0.0, -10.0])
    rng = np.random.default_rng(0)
    draws = np.array(
        [
            select(f, np.arange(5), target_size=10, pressure=0.05, keep_best=0, mode="poisson", rng=rng)[0]
            for _ in range(4000)
        ]
    )
    np.testing.assert_allclose(draws.mean(axis=0), expected_offspring(f, 10, 0.05), rtol=0.05)
    elite = np.array(
        [
            select(f, np.arange(5), target_size=1, pressure=0.55, keep_best=2, mode="poisson", rng=rng)[0]
            for _ in range(500)
        ]
    )
    assert (elite[:, 0] >= 1).all() and (elite[:, 1] >= 1).all()  # ties (0.0, 0.0, 0.0) go to the lowest id
    assert (elite[:, 4] == 0).mean() > 0.9


@pytest.mark.parametrize("keep_best", [0, 1, 3, 9])
def test_the_best_and_the_elite_follow_the_ranking_ties_and_nan_included(keep_best):
    rng = np.random.default_rng(keep_best)
    for _ in range(200):
        n = int(rng.integers(1, 9))
        f = rng.choice([np.nan, -0.0, 0.0, 1.0, 2.5, -3.0], size=n)
        ids = rng.permutation(100)[:n]
        counts, best = select(f, ids, target_size=0, pressure=0.55, keep_best=keep_best, mode="poisson", rng=rng)
        order = ranking(f, ids)
        assert best == order[0]
        assert (counts[order[:keep_best]] >= 1).all() and (counts[order[keep_best:]] == 0).all()


def test_breeding_mutates_the_copies_exactly_as_mutate_does_and_never_the_parents():
    parents = parents_with_offspring([2, 1, 1, 3])
    params = Params(**{**NOTHING, "p_weight": 1.0, "p_insert_synapse": 0.5, "p_insert_neuron": 0.5})
    everyone = breed(parents, params, run_key(7), first_id=100)
    unmutated = breed(parents, Params(**NOTHING), run_key(7), first_id=100)
    copies = unmutated.take(np.arange(4, 11))
    mutate(copies, params, run_key(7))
    for name in ("alive", "bias", "decay", "weights", "connected"):
        np.testing.assert_array_equal(getattr(everyone, name)[4:], getattr(copies, name), err_msg=name)
        np.testing.assert_array_equal(getattr(everyone, name)[:4], getattr(parents, name), err_msg=name)


@pytest.mark.parametrize("mode", ["poisson", "rank"])
def test_selecting_a_generation_penalises_size_and_draws_what_select_draws(mode):
    everyone = parents_with_offspring([1, 1, 1, 1])
    everyone.alive[1, 5] = True  # one more hidden neuron
    everyone.connected[2, 5, 0] = everyone.connected[3, 4, 0] = True  # and synapses
    raw = np.array([2.0, 2.5, 2.5, 1.0])
    params = Params(population=6, cost_neuron=0.25, cost_synapse=0.125, selection=mode, keep_best=2)
    chosen = select_generation(everyone, raw, params, np.random.default_rng(5))
    hidden, synapses = everyone.sizes()
    assert hidden[1] == hidden[0] + 1 and synapses[2] == synapses[0] + 1  # ([3, 4, 0] was already connected)
    np.testing.assert_array_equal(everyone.system_fitness, raw - 0.25 * hidden - 0.125 * synapses)
    np.testing.assert_array_equal(chosen.hidden, hidden)
    np.testing.assert_array_equal(chosen.synapses, synapses)
    counts, best = select(
        everyone.system_fitness,
        everyone.ids,
        target_size=6,
        pressure=params.selection_pressure,
        keep_best=2,
        mode=mode,
        rng=np.random.default_rng(5),
    )
    assert chosen.best == best
    np.testing.assert_array_equal(everyone.offspring, counts)  # S's counts, in place
    assert chosen.parents == np.count_nonzero(counts >= 1)
    f = everyone.system_fitness
    assert chosen.centers == (f.mean(), np.median(f), raw.mean(), np.median(raw))


def test_breeding_refuses_negative_offspring_counts_and_take_an_index_out_of_range():
    parents = parents_with_offspring([1, -1, 2, 0])
    with pytest.raises(ValueError, match="offspring counts must not be negative"):
        breed(parents, Params(**NOTHING), run_key(7), first_id=100)
    with pytest.raises(IndexError):
        parents.take([4])
