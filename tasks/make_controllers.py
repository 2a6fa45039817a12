"""Regenerate the modular neural controllers (Fig. 5.34-5.35) from so2-oscillator and vrn.

python tasks/make_controllers.py
"""

import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ens3 import NeuroModule, Neuron, Synapse
from tasks import load_module


def build(
    name: str,
    thoracic_signs: Sequence[tuple[str, float]],
    leg_joint_groups: Iterable[Iterable[float]],
    backbone: float,
    figure: str,
    description: str,
    save: bool = True,
    rate_hz: float = 25.6,
    backbone_from: str = "vrn",
    turn_posture: Mapping[int, float] | None = None,
    turn_gain: float = 3.0,
) -> NeuroModule:
    so2, vrn = load_module("so2-oscillator"), load_module("vrn")
    neurons, synapses = [], []
    nid = iter(range(1000))
    I1, I2 = next(nid), next(nid)
    neurons += [Neuron(I1, "input", label="I1"), Neuron(I2, "input", label="I2")]
    # the oscillator, its outputs now hidden neurons
    osc = {}
    for n in so2.neurons:
        osc[n.id] = next(nid)
        neurons.append(Neuron(osc[n.id], "hidden", bias=n.bias, label=n.label))
    for s in so2.synapses:
        synapses.append(Synapse(osc[s.source], osc[s.target], s.weight))
    O1, O2 = osc[so2.outputs[0].id], osc[so2.outputs[1].id]
    # two VRNs: the left one (y = I1, an obstacle or sound on the right) drives the left thoracic motors,
    # the right one (y = I2) the right ones; x = oscillator output O1
    vrn_out = {}
    for side, y in (("R", I2), ("L", I1)):
        ids = {}
        for n in vrn.neurons:
            if n.role == "input":
                ids[n.id] = O1 if n.label == "x" else y
            else:
                ids[n.id] = next(nid)
                label = f"V{side}" if n.role == "output" else f"{n.label}{side}"
                neurons.append(Neuron(ids[n.id], "hidden", bias=n.bias, label=label))
        for s in vrn.synapses:
            synapses.append(Synapse(ids[s.source], ids[s.target], s.weight))
        vrn_out[side] = ids[vrn.outputs[0].id]
    # turn_posture {thoracic motor index: shift} (not used by the shipped modules; docs/robots-measurements.md,
    # "Obstacle avoidance", variants tried): a posture held only while turning on the spot
    turning, g = [], float(turn_gain)
    if turn_posture:
        # two turn detectors: TL = tanh(g (I1 - I2) - g) is ≈ +1 only while turning left (I1 = +1, I2 = -1), TR the
        # same for right; TL + TR is 2 tanh(-g) ≈ -2 whenever I1 = I2 (forward, backward, any y of Fig. 5.33, stop)
        # and ≈ 0 while turning
        for label, a, b in (("TL", I1, I2), ("TR", I2, I1)):
            t = next(nid)
            turning.append(t)
            neurons.append(Neuron(t, "hidden", bias=-g, label=label))
            synapses += [Synapse(a, t, g), Synapse(b, t, -g)]
    motors = []
    for k, (side, sign) in enumerate(thoracic_signs):
        shift = (turn_posture or {}).get(k, 0.0)
        # weight w from TL and TR and the bias 2 w tanh(g): the turn detectors add exactly 0 to the motor's input
        # when I1 = I2 and `shift` while turning (TL, TR = tanh(g), tanh(-3 g))
        w = shift / (3.0 * math.tanh(g) - math.tanh(3.0 * g))
        m = next(nid)
        motors.append(Neuron(m, "output", bias=2.0 * w * math.tanh(g), label=f"M{k}"))
        synapses.append(Synapse(vrn_out[side], m, sign * 1.0))
        if shift:
            synapses += [Synapse(t, m, w) for t in turning]
    k = len(thoracic_signs)
    for group in leg_joint_groups:
        for sign in group:
            m = next(nid)
            motors.append(Neuron(m, "output", label=f"M{k}"))
            k += 1
            synapses.append(Synapse(O2, m, sign * 1.0))
    if backbone:
        # the backbone follows O1 through both VRNs (SPEC §5: O1 drives the thoracic joints and the backbone through
        # the VRNs' x inputs), so it reverses with the legs when walking backward, stops with them at y = 0 and
        # cancels while turning (one VRN reversed); backbone_from="o1" is the older direct connection
        m = next(nid)
        motors.append(Neuron(m, "output", label=f"M{k}"))
        if backbone_from == "vrn":
            synapses.append(Synapse(vrn_out["R"], m, float(backbone)))
            synapses.append(Synapse(vrn_out["L"], m, float(backbone)))
        else:
            synapses.append(Synapse(O1, m, float(backbone)))
    module = NeuroModule(
        tuple(neurons + motors),
        tuple(synapses),
        name=name,
        meta={"figure": figure, "section": "5.2.3", "rate_hz": rate_hz, "description": description},
    )
    if save:
        module.save(Path(__file__).resolve().parent / "modules" / f"{name}.json")
    return module


def wd02(save: bool = False, backbone: float = 0.2, **variant: Any) -> NeuroModule:
    """AMOS-WD02's modular controller, trot: diagonal legs in phase. Thoracic M0 front-right, M1 hind-right, M2
    front-left, M3 hind-left; basal M4..M7 in the same leg order; backbone M8. ``backbone`` (the weight from each
    VRN; 0 leaves out M8, so the controller holds the backbone still) and ``variant`` (options of :func:`build`, e.g.
    ``turn_posture``) make the variants that are measured but not shipped (benchmarks/wd02_battery.py)."""
    return build(
        "modular-controller-wd02",
        [("R", 1), ("R", -1), ("L", -1), ("L", 1)],
        [(-0.35, 0.35, 0.35, -0.35)],
        backbone,
        "Fig. 5.34",
        "Modular neural controller of AMOS-WD02 (trot): the SO(2) oscillator (O1, O2), two VRNs (x = O1; y = I1 "
        "for the left, y = I2 for the right thoracic motors) and motor neurons. Thoracic M0 front-right, M1 "
        "hind-right, M2 front-left, M3 hind-left (from the VRNs, weights +1, -1, -1, +1: diagonal legs in "
        "phase); basal M4-M7 in the same leg order (from O2, weights -0.35, +0.35, +0.35, -0.35: a leg is lifted "
        "while it swings forward); backbone M8 (from both VRNs, +0.2 each: O1 through the VRNs, so it reverses, "
        "stops and cancels with the thoracic motors). Tuned in yars_compat at 25.6 Hz (outputs held for 3 steps "
        "of the 75 Hz robot). Inputs I1, I2 are the preprocessing outputs (right, left): -1 walks forward, +1 "
        "reverses the opposite side's thoracic motors (turning away), 0 stops them.",
        save=save,
        **variant,
    )


def _signed(size: float, signs: Iterable[float]) -> str:
    """``size`` times each sign, as the module descriptions list weights: "+0.4, -0.4, ..."."""
    return ", ".join(f"{size * sign:+g}" for sign in signs)


def wd06(save: bool = False, thoracic_gain: float = 0.4, basal: float = 0.45, distal: float = -0.2) -> NeuroModule:
    """AMOS-WD06's modular controller, tripod: (front-right, middle-left, hind-right) against (front-left,
    middle-right, hind-left). Thoracic M0-M2 right front/middle/hind, M3-M5 left; basal M6-M11 and distal M12-M17 in
    the same leg order. ``thoracic_gain``, ``basal`` and ``distal`` are the weights' sizes (a negative ``distal``
    flexes the tibia while the leg is up). The shipped 0.4 walks at the book's ≈ 0.07 m/s; the tibia flexed while up
    keeps the short-striding front and hind feet from dragging (docs/robots-measurements.md); other values make the
    variants measured in benchmarks/wd06_battery.py."""
    tripod = (1, -1, 1, -1, 1, -1)
    g = thoracic_gain
    tibia = "flexes while the leg is up, so the feet do not drag" if distal < 0 else "extends while the leg is up"
    return build(
        "modular-controller-wd06",
        [("R", g), ("R", -g), ("R", g), ("L", -g), ("L", g), ("L", -g)],
        [tuple(-basal * s for s in tripod), tuple(distal * s for s in tripod)],
        False,
        "Fig. 5.35",
        "Modular neural controller of AMOS-WD06 (tripod): the same oscillator and VRNs as the AMOS-WD02 "
        "controller; thoracic M0-M2 right front/middle/hind and M3-M5 left (from the VRNs, weights "
        f"{_signed(g, tripod)}: front-right, middle-left and hind-right in phase; 0.4 walks at the book's "
        f"speed, about 0.07 m/s); basal M6-M11 (from O2, weights {_signed(-basal, tripod)}: a leg is lifted "
        f"while it swings forward) and distal M12-M17 (from O2, {_signed(distal, tripod)}: the tibia {tibia}) "
        "in the same leg order. No backbone motor: it is held fixed while walking. Tuned in yars_compat at "
        "25.6 Hz (outputs held for 3 steps of the 75 Hz robot).",
        save=save,
    )


def main() -> None:
    # Weights tuned in the simulator (docs/robots.md, "Walking"): the network runs at 25.6 Hz (yars_compat holds its
    # outputs for 3 control steps of the 75 Hz robot). Basal motors move against O2 (sign -) so that a leg is up while
    # it protracts (the VRN output with y = -1 is about -O1, and O2 lags O1 by ~90 deg); small basal/distal amplitudes
    # keep the body up (the servos stall when a leg is depressed far). WD02's backbone follows O1 through both VRNs
    # (+0.2 each ≈ the amplitude of the earlier direct O1 weight -0.3 at y = -1), so walking backward is as fast as
    # forward (docs/modules.md).
    wd02(save=True)
    wd06(save=True)


if __name__ == "__main__":
    main()
