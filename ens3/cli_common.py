"""What every ens3 command shares: a user error is one line ``error: …`` and exit status 2."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click

from ens3.errors import Ens3Error


class UserError(click.ClickException):
    """A user-caused error, shown as one line on stderr, exit status 2."""

    exit_code = 2

    def show(self, file: Any = None) -> None:
        click.echo(f"error: {self.message}", err=True)


class ErrorGroup(click.Group):
    """A command group whose commands turn every :class:`Ens3Error`, and every system error on a named file (the
    disk full, no permission), into a :class:`UserError`."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except Ens3Error as exc:
            raise UserError(str(exc)) from None
        except OSError as exc:
            if exc.filename is None or exc.strerror is None:
                raise
            raise UserError(f"{exc.filename}: {exc.strerror}") from None


def check_writable(path: Path | None) -> None:
    """Refuse an output path whose folder does not exist, before any work is done."""
    if path is not None and not path.resolve().parent.is_dir():
        raise UserError(f"{path}: the folder {path.parent} does not exist; create it first")
