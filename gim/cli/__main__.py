"""``python -m gim.cli``."""

from gim.cli import main

main()
