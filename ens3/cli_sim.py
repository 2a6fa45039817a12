"""``ens3 sim``: a book controller on a walking machine in PyBullet, measured (docs/robots.md).

Registered on the ``ens3`` group by :mod:`ens3.cli`.
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from ens3.cli_common import check_writable


@click.command()
@click.option("--robot", required=True, help="amos-wd02 or amos-wd06.")
@click.option("--controller", required=True, help="forward, backward, left, right or obstacle-avoidance.")
@click.option("--arena", help="A built-in arena (open, obstacles, corner, deadlock, chair-legs, sound-source) or an "
                              "ens3.arena/1 file (default: bare flat ground).")
@click.option("--seconds", type=click.FloatRange(min=0, min_open=True), default=10.0, show_default=True)
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seeds the sensor noise.")
@click.option("--json", "as_json", is_flag=True, help="One JSON object (docs/robots.md, \"Walking\").")
@click.option("--plot", "plot_path", type=click.Path(dir_okay=False, path_type=Path),
              help="Draw the top-view trajectory over the arena as a PNG.")
def sim(robot: str, controller: str, arena: str | None, seconds: float, seed: int, as_json: bool,
        plot_path: Path | None) -> None:
    """Run a book controller on a walking machine in PyBullet and measure the episode.

    \b
    Example:
      ens3 sim --robot amos-wd02 --controller obstacle-avoidance --arena obstacles --seconds 60 --plot wd02.png
    """
    from yars_compat.controllers import plot_trajectory, simulate

    check_writable(plot_path)
    result = simulate(robot, controller, arena=arena, seconds=seconds, seed=seed)
    summary = result.summary()
    if plot_path is not None:
        plot_trajectory(result, plot_path)
    if as_json:
        click.echo(json.dumps(summary))
        return
    x, y, yaw = summary["final_pose"]
    rows = [("robot", robot), ("controller", controller), ("arena", summary["arena"]),
            ("time", f"{summary['seconds']:g} s"), ("path length", f"{summary['path_length_m']:.3f} m"),
            ("displacement", f"{summary['displacement_m']:.3f} m"),
            ("mean speed", f"{summary['mean_speed_mps']:.3f} m/s"),
            ("final pose", f"x {x:+.3f} m, y {y:+.3f} m, yaw {yaw:+.1f} deg"),
            ("heading change", f"{summary['heading_change_deg']:+.1f} deg"),
            ("collisions", str(summary["collisions"])), ("falls", str(summary["falls"]))]  # fmt: skip
    for key, value in rows:
        click.echo(f"{key:<15} {value}")


