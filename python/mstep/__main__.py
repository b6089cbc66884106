"""``python -m mstep``: the mstep command."""

from ._cli import main

main()
