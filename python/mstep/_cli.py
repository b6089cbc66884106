"""The ``mstep`` command, installed by pip: the C++ command line, in-process."""

import signal
import sys


def main() -> None:
    # The package's __init__ points the core at its data.
    from . import _core, _ray_runner

    signal.signal(signal.SIGINT, signal.SIG_DFL)  # Ctrl-C stops a long run at once
    _core.set_ray_sweep_runner(_ray_runner)  # mstep sweep --ray, mstep tune --ray
    try:
        code = _core.cli_main(["mstep", *sys.argv[1:]])
    finally:
        _core.set_ray_sweep_runner(None)
    sys.exit(code)


if __name__ == "__main__":
    main()
