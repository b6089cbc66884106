"""The ``mstep`` command, installed by pip: the C++ command line, in-process."""

import signal
import sys


def main() -> None:
    # The package's __init__ points the core at its data.
    from . import _cli_ray_sweep, _core

    signal.signal(signal.SIGINT, signal.SIG_DFL)  # Ctrl-C stops a long run at once
    _core.set_ray_sweep_runner(_cli_ray_sweep)  # mstep sweep --ray
    try:
        code = _core.cli_main(["mstep", *sys.argv[1:]])
    finally:
        _core.set_ray_sweep_runner(None)
    sys.exit(code)


if __name__ == "__main__":
    main()
