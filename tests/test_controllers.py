"""The book's sound-tropism and behaviour-fusion controllers, their fusion logic, and the block executor they use."""

from __future__ import annotations

import numpy as np
import pytest

from hinton.executor import Executor
from tasks import load_module


def test_running_a_block_is_stepping_row_by_row():
    module = load_module("auditory-signal-processing")
    rng = np.random.default_rng(3)
    block = rng.uniform(-1, 1, size=(57, 2))
    one, other = Executor(module), Executor(module)
    one.step(block[0])
    other.step(block[0])
    expected = np.array([one.step(row) for row in block[1:]])
    assert np.array_equal(other.run(block[1:]), expected)
    assert np.array_equal(other.outputs, one.outputs)


def test_a_block_of_the_wrong_width_is_refused():
    from ens3.errors import SignalError

    with pytest.raises(SignalError, match=r"3 column\(s\) but the network has 2 input neuron\(s\)"):
        Executor(load_module("auditory-signal-processing")).run(np.zeros((5, 3)))


def test_the_turn_posture_variant_moves_the_hind_legs_only_while_turning():
    """tasks/make_controllers.py build(..., turn_posture=...) (tried, not shipped: docs/robots-measurements.md): with
    I1 = I2 the motors are those of the plain build (after the detectors' first update from rest); while turning the
    hind thoracic motors sit further back."""
    from tasks.make_controllers import wd02

    plain, posture = Executor(wd02()), Executor(wd02(turn_posture={1: -0.5, 3: -0.5}))
    for inputs in ((-1.0, -1.0), (1.0, 1.0), (0.3, 0.3), (0.0, 0.0), (1.0, -1.0), (-1.0, 1.0)):
        plain.reset(), posture.reset()
        a = np.array([plain.step(np.array(inputs))[plain.network.outs] for _ in range(40)])
        b = np.array([posture.step(np.array(inputs))[posture.network.outs] for _ in range(40)])
        a, b = a[2:], b[2:]
        if inputs[0] == inputs[1]:
            np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
        else:
            np.testing.assert_allclose(b[:, [0, 2, 4, 5, 6, 7, 8]], a[:, [0, 2, 4, 5, 6, 7, 8]], rtol=0, atol=1e-12)
            assert (b[6:, [1, 3]].mean(axis=0) < a[6:, [1, 3]].mean(axis=0) - 0.3).all()  # hind legs back


# --- the fusion logic (table 5.1, scheduling, stop) ------------------------------------------------------------------

from ens3.errors import SimulatorError  # noqa: E402
from tasks import fusion  # noqa: E402
from tasks.controllers import ComposedController, Hearing  # noqa: E402
from tasks.simulation import simulate  # noqa: E402
from yars_compat.arenas import parse_arena  # noqa: E402
from yars_compat.robot import Robot  # noqa: E402


def test_table_5_1_has_one_row_for_every_combination_of_the_four_channels():
    assert len(fusion.TABLE_5_1) == 16
    assert {key for key in fusion.TABLE_5_1} == {
        (a, b, c, d) for a in (1, -1) for b in (1, -1) for c in (1, -1) for d in (1, -1)
    }
    assert {action for _, action in fusion.TABLE_5_1.values()} <= set(fusion.ACTIONS)


@pytest.mark.parametrize("ar, al", [(-1, -1), (1, -1), (-1, 1), (1, 1)])
def test_one_obstacle_is_avoided_whatever_the_sound(ar, al):
    assert fusion.fuse(1, -1, ar, al) == "TurnLeft"  # obstacle on the right: turn left, away from it
    assert fusion.fuse(-1, 1, ar, al) == "TurnRight"


def test_without_obstacles_the_machine_turns_toward_the_sound():
    assert fusion.fuse(-1, -1, -1, 1) == "TurnLeft"
    assert fusion.fuse(-1, -1, 1, -1) == "TurnRight"
    assert fusion.fuse(-1, -1, 1, 1) == "Forward"
    assert fusion.fuse(-1, -1, -1, -1) == "Forward"


def test_the_rows_printed_against_the_ir_priority_are_kept_as_printed():
    assert fusion.TABLE_5_1[(1, 1, -1, 1)] == ("sound tropism", "TurnLeft")
    assert fusion.TABLE_5_1[(1, 1, 1, -1)] == ("sound tropism", "TurnRight")
    assert fusion.fuse(1, 1, -1, -1) == fusion.fuse(1, 1, 1, 1) == "Backward"


def test_the_obstacle_avoidance_mode_ignores_the_sound_and_the_stop_overrides_everything():
    assert fusion.fuse(-1, -1, -1, 1, mode="Om") == "Forward"
    assert fusion.fuse(1, -1, -1, 1, mode="Om") == "TurnLeft"
    assert fusion.fuse(1, 1, 1, 1, stop=True) == "Stop"
    assert fusion.ACTIONS["Stop"] == (0.0, 0.0)


def test_the_schedule_alternates_om_and_cm_with_the_book_times():
    s = fusion.Schedule()
    assert (s.om_seconds, s.cm_seconds) == (3.2, 13.7)
    assert [s.mode(t) for t in (0.0, 3.1, 3.3, 16.8, 17.0, 20.0, 20.2)] == ["Om", "Om", "Cm", "Cm", "Om", "Om", "Cm"]
    with pytest.raises(ValueError, match="om_seconds"):
        fusion.Schedule(om_seconds=-1.0)
    with pytest.raises(ValueError, match="cycle"):
        fusion.Schedule(0.0, 0.0)


def test_the_amplitude_is_read_on_the_book_scale():
    t = np.arange(200) / 2000.0
    tone = 0.6 * np.sin(2 * np.pi * 200.0 * t)
    a = fusion.book_amplitude(np.stack([tone, np.zeros_like(tone)], axis=1))
    assert a[0] == pytest.approx(0.2, abs=1e-9) and a[1] == -1.0  # 2 · 0.6 − 1; silence −1
    assert list(fusion.book_amplitude(np.zeros((0, 2)))) == [-1.0, -1.0]


# --- hearing ----------------------------------------------------------------------------------------------------


def _stereo(amplitude: float, lead: str, n: int = 4000, delay_s: float = 0.0008) -> np.ndarray:
    t = np.arange(n) / 2000.0
    early, late = (amplitude * np.sin(2 * np.pi * 200.0 * (t - d)) for d in (0.0, delay_s))
    return np.stack([early, late] if lead == "right" else [late, early], axis=1)


@pytest.mark.parametrize("lead, expected", [("right", (1, -1)), ("left", (-1, 1))])
def test_hearing_tells_the_side_the_sound_arrives_from_first(lead, expected):
    hearing = Hearing()
    for block in np.array_split(_stereo(0.8, lead), 150):
        hearing.listen(block)
    assert hearing.detected and (hearing.ar, hearing.al) == expected


def test_hearing_in_silence_reports_no_sound():
    hearing = Hearing()
    rng = np.random.default_rng(0)
    for _ in range(100):
        hearing.listen(0.01 * rng.standard_normal((27, 2)))
    assert not hearing.detected and (hearing.ar, hearing.al) == (-1, -1)
    assert (hearing.amplitude < -0.9).all()


def test_the_hearing_controllers_need_the_auditory_sensor():
    with Robot("amos-wd02") as r, pytest.raises(SimulatorError, match="auditory=True"):
        ComposedController(r, "sound-tropism")


# --- the controllers on the machine ------------------------------------------------------------------------------


def _source_arena(start_xy, on=((0.0, 3600.0),)):
    return parse_arena(
        {
            "format": "ens3.arena/1",
            "size": [4.0, 4.0],
            "walls": False,
            "obstacles": [{"type": "cylinder", "center": [0.0, 0.0], "radius": 0.02, "height": 0.3}],
            "sound_sources": [
                {"position": [0.0, 0.0], "frequency_hz": 200.0, "amplitude": 1.0, "on": [list(i) for i in on]}
            ],
            "start": {"position": list(start_xy), "yaw_deg": 0.0},
        }
    )


def test_sound_tropism_turns_toward_a_source_on_the_left():
    run = simulate("amos-wd02", "sound-tropism", _source_arena((0.0, -0.45)), seconds=6.0, seed=1)
    silent = simulate("amos-wd02", "sound-tropism", _source_arena((0.0, -0.45), on=()), seconds=6.0, seed=1)
    assert run.summary()["heading_change_deg"] > 30  # counter-clockwise: toward +y, where the source is
    assert abs(silent.summary()["heading_change_deg"]) < 25  # without the tone it walks on
    assert run.source_distance[-1] < run.source_distance[0]


def test_sound_tropism_approaches_and_stops_near_a_source_ahead():
    s = simulate("amos-wd02", "sound-tropism", _source_arena((-0.64, 0.0)), seconds=15.0, seed=0).summary()
    assert s["stopped"] and s["final_source_distance_m"] < 0.2
    assert s["min_source_distance_m"] < 0.2 and not s["fell"]


def test_behaviour_fusion_turns_toward_the_sound_only_in_the_composite_mode():
    arena = _source_arena((0.0, -0.45))

    def actions(schedule):
        with Robot("amos-wd02", arena=arena, auditory=True, seed=2) as r:
            c = ComposedController(r, "behavior-fusion", schedule=schedule)
            c.reset(2)
            seen = set()
            for _ in range(300):
                c.step()
                seen.add((c.mode, c.action))
            return seen

    avoiding = actions(fusion.Schedule(om_seconds=100.0, cm_seconds=1.0))
    composite = actions(fusion.Schedule(om_seconds=0.0, cm_seconds=100.0))
    assert {mode for mode, _ in avoiding} == {"Om"} and {mode for mode, _ in composite} == {"Cm"}
    # nothing is on the right, so only the sound on the left can make it turn left
    assert ("Om", "TurnLeft") not in avoiding and ("Om", "Forward") in avoiding
    assert ("Cm", "TurnLeft") in composite


@pytest.mark.slow
def test_behaviour_fusion_wanders_avoids_and_stops_at_the_switched_on_source():
    run = simulate("amos-wd02", "behavior-fusion", "fusion", seconds=120.0, seed=0)
    s = run.summary()
    before = run.source_distance[: int(15 * 75)]  # the source is switched on at 15 s
    assert before.min() > 0.3 and s["path_length_m"] > 3.0  # wandering first
    assert s["stopped"] and s["final_source_distance_m"] < 0.2
    assert not s["fell"]


@pytest.mark.parametrize("distance, heard", [(0.4, True), (0.8, False)])
def test_a_standing_machine_hears_the_source_at_40_cm_but_not_at_80_cm(distance, heard):
    """Table 6.1 (40 cm: 100 %, 80 cm: 0 %); tasks.behaviours.sound.detection measures all bearings and 60 cm."""
    with Robot("amos-wd02", arena=_source_arena((0.0, -distance)), auditory=True, seed=0) as r:
        hearing = Hearing()
        r.reset(0)
        for _ in range(150):
            r.step(np.zeros(r.n_motors))
            hearing.listen(r.auditory_block)
    assert hearing.detected is heard
    assert (hearing.ar, hearing.al) == ((-1, 1) if heard else (-1, -1))  # the source is on the left


# --- the whole controller as C ---------------------------------------------------------------------------------

import shutil  # noqa: E402
import subprocess  # noqa: E402

_GCC = shutil.which("gcc")
_MAIN_C = r"""
#include <stdio.h>
#include "ctrl.h"
/* stdin: per step, the number of auditory samples k, k stereo samples, then the IR readings (doubles);
   stdout: the motors after each step */
int main(void)
{
    ctrl_state s;
    double k, mic[2], ir[CTRL_N_INPUTS + 1], motors[CTRL_N_OUTPUTS];
    ctrl_reset(&s);
    while (fread(&k, sizeof k, 1, stdin) == 1) {
        long i;
        for (i = 0; i < (long)k; ++i) {
            if (fread(mic, sizeof mic, 1, stdin) != 1) return 1;
            ctrl_hear(&s, mic);
        }
        if (CTRL_N_INPUTS > 0 && fread(ir, sizeof(double), CTRL_N_INPUTS, stdin) != CTRL_N_INPUTS) return 2;
        ctrl_step(&s, ir, motors);
        fwrite(motors, sizeof motors, 1, stdout);
    }
    return 0;
}
"""


def _record(kind: str, robot: str, steps: int):
    """Run the Python controller; the sensor values it consumed each step and the motors it sent."""
    arena = _source_arena((-0.6, 0.05), on=((1.0, 3600.0),))
    with Robot(f"amos-{robot}", arena=arena, auditory=kind != "obstacle-avoidance", seed=4) as r:
        c = ComposedController(r, kind)
        c.reset(4)
        stream, motors, actions = [], [], set()
        for _ in range(steps):
            block = r.auditory_block if r.auditory is not None else np.zeros((0, 2))
            stream += [np.array([len(block)], float), block.ravel(), c._sensors[: r.n_ir] if c.preprocessing else []]
            c.step()
            motors.append(c.motors.copy())
            actions.add((c.mode, c.action))
    return np.concatenate(stream), np.array(motors), actions


@pytest.mark.skipif(_GCC is None, reason="needs gcc")
@pytest.mark.parametrize(
    "kind, robot", [("behavior-fusion", "wd02"), ("sound-tropism", "wd02"), ("obstacle-avoidance", "wd06")]
)
def test_a_whole_controller_exported_as_c_sends_the_same_motors(kind, robot, tmp_path):
    from click.testing import CliRunner

    from ens3.cli import main

    result = CliRunner().invoke(
        main, ["export", f"{kind}-{robot}", "--format", "c", "-o", str(tmp_path / "ctrl.c"), "--prefix", "ctrl"]
    )
    assert result.exit_code == 0, result.output
    (tmp_path / "main.c").write_text(_MAIN_C)
    flags = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2"]
    build = subprocess.run(
        [_GCC, *flags, "-o", "prog", "main.c", "ctrl.c", "-lm"], cwd=tmp_path, capture_output=True, text=True
    )
    assert build.returncode == 0 and build.stderr == "", build.stderr
    stream, expected, actions = _record(kind, robot, 1800)  # 24 s: Om, Cm, Om again for the fusion
    run = subprocess.run([str(tmp_path / "prog")], input=stream.tobytes(), capture_output=True, check=True)
    got = np.frombuffer(run.stdout).reshape(expected.shape)
    np.testing.assert_array_equal(got, expected)
    if kind != "obstacle-avoidance":  # the run exercised the fusion: turning toward the sound and stopping
        assert {"TurnLeft", "TurnRight"} & {a for _, a in actions} and ("Cm", "Stop") in actions
    if kind == "behavior-fusion":
        assert {m for m, _ in actions} == {"Om", "Cm"}


def test_a_controller_exports_only_as_c(tmp_path):
    from click.testing import CliRunner

    from ens3.cli import main

    result = CliRunner().invoke(
        main, ["export", "behavior-fusion-wd02", "--format", "json", "-o", str(tmp_path / "c.json")]
    )
    assert result.exit_code == 2 and "only as C" in result.output
