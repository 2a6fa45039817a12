"""``ens3 sim``: a book controller, or any network, on a walking machine in PyBullet, measured (docs/robots.md,
docs/controllers.md).

Registered on the ``ens3`` group by :mod:`ens3.cli`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import click

from ens3.cli.common import OneLineCommand, UserError, check_writable

if TYPE_CHECKING:
    from ens3.neuromodule import NeuroModule

_CONTROLLER_HELP = (
    "forward, backward, left, right, obstacle-avoidance, sound-tropism, behavior-fusion, or NETWORK: a "
    "network file, library module or run directory (its best network) run on the raw sensors."
)


@click.command(cls=OneLineCommand)
@click.option("--robot", required=True, help="amos-wd02 or amos-wd06.")
@click.option("--controller", required=True, help=_CONTROLLER_HELP)
@click.option(
    "--arena",
    help=(
        "A built-in arena (open, obstacles, corner, deadlock, corridor, chair-legs, "
        "sound-source, fusion) or an ens3.arena/1 file (default: bare flat ground)."
    ),
)
@click.option("--seconds", type=click.FloatRange(min=0, min_open=True), default=10.0, show_default=True)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seeds the sensor noise.")
@click.option("--gui", is_flag=True, help="Show the run in PyBullet's window, in real time (needs a display).")
@click.option(
    "--video",
    "video_path",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Render the run headless to a .mp4 or .gif file.",
)
@click.option("--json", "as_json", is_flag=True, help='One JSON object (docs/robots.md, "Walking").')
@click.option(
    "--plot",
    "plot_path",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Draw the top-view trajectory over the arena as a PNG.",
)
def sim(
    robot: str,
    controller: str,
    arena: str | None,
    seconds: float,
    seed: int,
    gui: bool,
    video_path: Path | None,
    as_json: bool,
    plot_path: Path | None,
) -> None:
    """Run a book controller on a walking machine in PyBullet and measure the episode.

    \b
    Examples:
      ens3 sim --robot amos-wd02 --controller obstacle-avoidance --arena obstacles --seconds 60 --plot wd02.png
      ens3 sim --robot amos-wd02 --controller sound-tropism --arena sound-source --seconds 40 --json
      ens3 sim --robot amos-wd06 --controller forward --seconds 5 --video wd06.mp4
    """
    from tasks.controllers import CONTROLLERS
    from tasks.simulation import plot_trajectory, simulate
    from yars_compat.video import check_video_path

    check_writable(plot_path)
    check_writable(video_path)
    if video_path is not None:
        check_video_path(video_path)
    if plot_path is not None and plot_path.suffix.lower() != ".png":
        raise UserError(f"{plot_path}: the trajectory plot is a PNG; give a file ending in .png")
    network, parts = (controller, None) if controller in CONTROLLERS else _network(controller, robot, CONTROLLERS)
    result = simulate(robot, network, arena=arena, seconds=seconds, seed=seed, parts=parts, gui=gui, video=video_path)
    summary = result.summary()
    if plot_path is not None:
        plot_trajectory(result, plot_path)
    written = {key: str(path) for key, path in (("video", video_path), ("plot", plot_path)) if path is not None}
    summary.update(written)
    if as_json:
        click.echo(json.dumps(summary))
        return
    x, y, yaw = summary["final_pose"]
    rows = [
        ("robot", robot),
        ("controller", summary["controller"]),
        ("arena", summary["arena"]),
        ("time", f"{summary['seconds']:g} s"),
        ("path length", f"{summary['path_length_m']:.3f} m"),
        ("displacement", f"{summary['displacement_m']:.3f} m"),
        ("mean speed", f"{summary['mean_speed_mps']:.3f} m/s"),
        ("final pose", f"x {x:+.3f} m, y {y:+.3f} m, yaw {yaw:+.1f} deg"),
        ("heading change", f"{summary['heading_change_deg']:+.1f} deg"),
        ("collisions", f"{summary['collisions']} ({summary['leg_collisions']} of the legs)"),
        ("falls", str(summary["falls"])),
    ]
    if "min_source_distance_m" in summary:
        rows += [
            (
                "source",
                (
                    f"nearest {summary['min_source_distance_m']:.3f} m, at the end "
                    f"{summary['final_source_distance_m']:.3f} m"
                ),
            ),
            ("stopped", "yes" if summary["stopped"] else "no"),
        ]
    for key, value in rows + list(written.items()):
        click.echo(f"{key:<15} {value}")


def _network(
    source: str, robot: str, controllers: tuple[str, ...]
) -> tuple[NeuroModule, None] | tuple[str, dict[str, NeuroModule]]:
    """What ``--controller NETWORK`` runs: the network on the raw sensors, ``(network, None)``; or, for the run of a
    simulator task that evolves one part of a book controller, that controller with the evolved part in place,
    ``(controller name, {part: network})``. A word that is neither a controller nor a network is refused."""
    from ens3.checkpoint import find_checkpoint, load_checkpoint
    from ens3.cli.networks import is_unknown_name, resolve_network
    from tasks import SimTask, get_task

    if is_unknown_name(source):
        raise UserError(
            f"unknown controller {source!r}: choose one of {', '.join(controllers)}, or give a network "
            "file or library module (`ens3 modules` lists them)"
        )
    path = Path(source)
    if not (path.is_dir() or path.suffix == ".h5"):  # a network file or a module
        return resolve_network(source).with_(name=source), None  # it goes by what the user called it
    checkpoint = load_checkpoint(find_checkpoint(path))  # a run: its best network, of the task the run evolved
    network, task = checkpoint.network().with_(name=source), get_task(checkpoint.task)
    if not isinstance(task, SimTask) or task.evolve == "modular":  # the whole controller, or no controller's part
        return network, None
    if task.robot != robot:
        raise UserError(
            f"{source} evolved the {task.evolve} of {task.robot}'s {task.controller} controller; "
            f"give --robot {task.robot}"
        )
    return task.controller, task.parts(network)
