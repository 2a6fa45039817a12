"""What every ens3 command shares: a user error is one line ``error: …`` and exit status 2."""

from __future__ import annotations

from typing import Any

import click

from ens3.errors import Ens3Error


class UserError(click.ClickException):
    """A user-caused error, shown as one line on stderr, exit status 2."""

    exit_code = 2

    def show(self, file: Any = None) -> None:
        click.echo(f"error: {self.message}", err=True)


class ErrorGroup(click.Group):
    """A command group whose commands turn every :class:`Ens3Error` into a :class:`UserError`."""

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except Ens3Error as exc:
            raise UserError(str(exc)) from None
