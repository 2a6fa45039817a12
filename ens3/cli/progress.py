"""Progress of an evolution on stderr: a live line on a terminal (rich), plain lines otherwise, or nothing.

On a terminal, a simulator task also gets a second bar within each generation: individuals evaluated so
far and episodes per second (a simulator generation takes seconds to minutes).
"""

from __future__ import annotations

import sys
import time
from typing import TYPE_CHECKING

from ens3.evolution import Evolution, Generation

if TYPE_CHECKING:
    from rich.progress import TaskID


def _line(run: Evolution, done: Generation, generations: int | None) -> str:
    r = done.row
    total = f"/{generations}" if generations else ""
    return (
        f"generation {done.generation}{total}  best {r['best_system']:.4f} (raw {r['best_raw']:.4f})  "
        f"mean {r['mean_system']:.4f}  best size {r['best_hidden']}h/{r['best_synapses']}s  "
        f"population {r['population']}  {r['evaluations_per_s']:.0f} evaluations/s"
        + (f"  {r['penalised']} penalised" if r.get("penalised") else "")
    )


class Progress:
    """Reports each generation; ``quiet`` prints nothing but warnings and errors."""

    def __init__(self, generations: int | None, quiet: bool = False) -> None:
        self.generations = generations
        self.quiet = quiet
        self._live = None
        if not quiet and sys.stderr.isatty():
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn
            from rich.progress import Progress as Bar

            self._bar = Bar(
                TextColumn("[bold]ENS³"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                TextColumn("{task.description}"),
                console=Console(stderr=True),
            )
            self._task = self._bar.add_task("", total=generations)
            self._inner: TaskID | None = None
            self._bar.start()
            self._live = self._bar
        self._episodes = 1
        self._done = 0
        self._started = 0.0

    def begin_generation(self, run: Evolution) -> None:
        """A generation of ``run`` starts: for a simulator task, show the bar of its individuals."""
        from tasks.sim_task import SimTask

        if self._live is None or not isinstance(run.task, SimTask):
            return
        total = len(run.population) + int(run.population.offspring.sum())
        self._episodes = len(run.task.episodes)
        self._done, self._started = 0, time.perf_counter()
        label = f"generation {run.generation + 1}"
        if self._inner is None:
            self._inner = self._bar.add_task(label, total=total)
        self._bar.reset(self._inner, total=total, description=label, visible=True)

    def evaluated(self, n: int) -> None:
        """``n`` more individuals of the current generation are evaluated."""
        if self._live is None or self._inner is None:
            return
        self._done += n
        elapsed = time.perf_counter() - self._started
        rate = self._done * self._episodes / elapsed if elapsed > 0 else 0.0
        self._bar.update(self._inner, advance=n, description=f"individuals, {rate:.1f} episodes/s")

    def generation(self, run: Evolution, done: Generation) -> None:
        r = done.row
        if r.get("penalised") and r["penalised"] == r["population"]:
            self.say(
                f"warning: every individual of generation {done.generation} blew up and got the penalty "
                f"fitness (simulator errors, NaN states or falls: docs/tasks.md); is the task set up right?"
            )
        if self.quiet:
            return
        if self._live is not None:
            r = done.row
            self._bar.update(
                self._task,
                completed=done.generation,
                description=(
                    f"best {r['best_system']:.4f}  mean {r['mean_system']:.4f}  size {r['best_hidden']}h/"
                    f"{r['best_synapses']}s  pop {r['population']}  {r['evaluations_per_s']:.0f} eval/s"
                ),
            )
        else:
            print(_line(run, done, self.generations), file=sys.stderr, flush=True)

    def say(self, message: str) -> None:
        """A message the user must see even with --quiet when it is a warning."""
        if self.quiet and not message.startswith("warning"):
            return
        if self._live is not None:
            self._bar.console.print(message, markup=False, highlight=False)
        else:
            print(message, file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._live is not None:
            self._bar.stop()
            self._live = None
