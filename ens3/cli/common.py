"""What every ens3 command shares: a user error is one line ``error: …`` and exit status 2."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click
from click.exceptions import NoArgsIsHelpError

from ens3.errors import Ens3Error


class UserError(click.ClickException):
    """A user-caused error, shown as one line on stderr, exit status 2."""

    exit_code = 2

    def show(self, file: Any = None) -> None:
        click.echo(f"error: {self.message}", err=True)


def _one_line(ctx: click.Context, exc: click.UsageError) -> UserError:
    return UserError(f"{ctx.command_path}: {exc.format_message()} (see {ctx.command_path} --help)")


class OneLineCommand(click.Command):
    """Bad option values (``--steps abc``) and missing arguments become one line ``error: …``, exit 2 (click's own
    report is four lines)."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        try:
            return super().parse_args(ctx, args)
        except click.UsageError as exc:
            raise _one_line(ctx, exc) from None


class ErrorGroup(click.Group):
    """A command group whose commands turn every :class:`Ens3Error`, every system error on a named file (the disk
    full, no permission) and every usage error into a :class:`UserError`."""

    command_class = OneLineCommand

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        try:
            return super().parse_args(ctx, args)
        except NoArgsIsHelpError:  # the bare group: its help, as click shows it
            raise
        except click.UsageError as exc:
            raise _one_line(ctx, exc) from None

    def resolve_command(self, ctx: click.Context, args: list[str]) -> Any:
        try:
            return super().resolve_command(ctx, args)
        except click.UsageError as exc:  # no such command
            raise UserError(f"{exc.format_message()} {self.commands_hint(ctx)}") from None

    def commands_hint(self, ctx: click.Context) -> str:
        """What an unknown command's error adds."""
        return f"(see {ctx.command_path} --help)"

    def invoke(self, ctx: click.Context) -> Any:
        try:
            return super().invoke(ctx)
        except Ens3Error as exc:
            raise UserError(str(exc)) from None
        except OSError as exc:
            if exc.filename is None or exc.strerror is None:
                raise
            raise UserError(f"{exc.filename}: {exc.strerror}") from None
        except KeyboardInterrupt:  # click would say "Aborted!"; evolve and resume stop at a generation themselves
            click.echo(
                f"{ctx.command_path} {ctx.invoked_subcommand}: interrupted; files are written only when "
                "complete, so none was left half-written",
                err=True,
            )
            ctx.exit(130)


def check_writable(path: Path | None) -> None:
    """Refuse an output path whose folder does not exist, before any work is done."""
    if path is not None and not path.resolve().parent.is_dir():
        raise UserError(f"{path}: the folder {path.parent} does not exist; create it first")


#: the image formats matplotlib writes (with Pillow, a dependency of it), by file suffix
FIGURE_SUFFIXES = (".png", ".svg", ".pdf", ".jpg", ".jpeg", ".webp", ".tif", ".tiff", ".eps", ".ps")


def check_figure(path: Path | None) -> None:
    """:func:`check_writable`, and refuse a figure file whose suffix names no image format matplotlib writes."""
    check_writable(path)
    if path is not None and path.suffix.lower() not in FIGURE_SUFFIXES:
        raise UserError(
            f"{path}: a figure is written as {', '.join(s[1:] for s in FIGURE_SUFFIXES)}, by the file's "
            "suffix; give a name ending in one of them (e.g. .png)"
        )
