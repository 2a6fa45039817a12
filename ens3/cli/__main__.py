"""``python -m ens3.cli``: the same as the ``ens3`` command."""

from ens3.cli.main import main

main()
