"""The ``mstep`` command, installed by pip: the C++ command line, in-process."""

import signal
import sys


def main() -> None:
    from . import _core  # the package's __init__ points the core at its data

    signal.signal(signal.SIGINT, signal.SIG_DFL)  # Ctrl-C stops a long run at once
    sys.exit(_core.cli_main(["mstep", *sys.argv[1:]]))


if __name__ == "__main__":
    main()
