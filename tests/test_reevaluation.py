"""``ens3 evaluate``: a simulator run's best ever and parents evaluated again on fixed seeds and ranked."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from ens3.backends import ProcessBackend
from ens3.checkpoint import load_checkpoint
from ens3.cli import main
from ens3.reevaluation import candidates_of, reevaluate
from tasks import get_task

OBSTACLE = get_task("obstacle-avoidance-wd02")


def ens3(*args):
    return CliRunner().invoke(main, [str(a) for a in args])


@pytest.fixture(scope="module")
def sim_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("evaluate") / "oa"
    result = ens3(
        "evolve",
        "obstacle-avoidance-wd02",
        "--generations",
        3,
        "--population",
        4,
        "--set",
        "evaluation_steps=20",
        "--set",
        "cost_synapse=0.01",
        "--out",
        out,
        "--quiet",
    )
    assert result.exit_code == 0, result.output
    return out


def test_the_best_ever_and_every_parent_meet_the_same_seeds_and_are_ranked_by_mean_system_fitness(sim_run):
    checkpoint = load_checkpoint(sim_run)
    ranked = reevaluate(checkpoint, OBSTACLE, 3)
    parents, best = checkpoint.population, checkpoint.best
    ids = [c.id for c in ranked]
    assert (
        sorted(ids) == sorted(set(parents.ids.tolist()) | {int(best.ids[0])}) == sorted(candidates_of(checkpoint).ids)
    )
    assert [c.id for c in ranked if c.best_ever] == [int(best.ids[0])]
    means = [c.mean for c in ranked]
    assert means == sorted(means, reverse=True) and all(c.scores.shape == (3,) for c in ranked)
    first = ranked[0]
    network = checkpoint.network(f"id:{first.id}")
    cost = 0.01 * len(network.synapses)
    again = [np.mean(OBSTACLE.evaluate_network(network, seed, 20, {})[0]) - cost for seed in range(3)]
    assert first.scores.tolist() == pytest.approx(again, abs=1e-12)  # episode seeds 0, 1, 2, minus the cost
    recorded = {int(i): float(f) for i, f in zip(parents.ids, parents.system_fitness)}
    recorded.setdefault(int(best.ids[0]), float(best.system_fitness[0]))  # a parent still: its last evaluation
    assert all(c.recorded == recorded[c.id] for c in ranked)
    with ProcessBackend(2) as backend:  # any backend, the same figures
        on_two = reevaluate(checkpoint, OBSTACLE, 3, backend)
    assert [(c.id, c.scores.tolist()) for c in on_two] == [(c.id, c.scores.tolist()) for c in ranked]


def test_ens3_evaluate_prints_the_ranking_and_how_to_export_the_first(sim_run, tmp_path):
    result = ens3("evaluate", sim_run, "--evaluations", 2, "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert (data["task"], data["generation"], data["evaluations"]) == ("obstacle-avoidance-wd02", 3, 2)
    first = data["candidates"][0]
    assert len(first["system"]) == 2 and first["mean_system"] == pytest.approx(np.mean(first["system"]))
    text = ens3("evaluate", sim_run, "--evaluations", 2)
    assert text.exit_code == 0 and f"id:{first['id']}" in text.output.splitlines()[2]
    command = text.output.strip().splitlines()[-1]
    assert command == f"export the first: ens3 export {sim_run} --individual id:{first['id']} -o FILE.json"
    exported = ens3("export", sim_run, "--individual", f"id:{first['id']}", "-o", tmp_path / "first.json")
    assert exported.exit_code == 0 and (tmp_path / "first.json").exists()


def test_a_deterministic_run_or_a_missing_one_is_refused(tmp_path):
    buffer_run = tmp_path / "lowpass"
    assert (
        ens3(
            "evolve",
            "auditory-lowpass",
            "--generations",
            1,
            "--population",
            4,
            "--set",
            "evaluation_steps=600",
            "--out",
            buffer_run,
            "--quiet",
        ).exit_code
        == 0
    )
    refused = ens3("evaluate", buffer_run)
    assert refused.exit_code == 2 and "is deterministic" in refused.output and "rank:K" in refused.output
    missing = ens3("evaluate", tmp_path / "nothing")
    assert missing.exit_code == 2 and "error:" in missing.output
    bad = ens3("evaluate", buffer_run, "--evaluations", 0)
    assert bad.exit_code == 2
