"""Entry point for ``python -m nace_cli``."""

from nace_cli.cli import main

main()
