"""plotlib: what the plot scripts share (scripts/plot-*, scripts/estimator-study).

ensure_matplotlib(tool, script): import matplotlib with the Agg backend; when the python3
first on PATH (a virtualenv, pyenv) lacks it, re-run `script` under the system python, where
Debian's python3-matplotlib (scripts/setup) lives; exit 1 with a one-line message when
neither has it. Call it first: the re-run starts the script again (stdin not yet read).
"""
import os
import sys

SYSTEM_PYTHON = "/usr/bin/python3"


def ensure_matplotlib(tool, script):
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        if os.path.realpath(sys.executable) != os.path.realpath(SYSTEM_PYTHON) and os.access(SYSTEM_PYTHON, os.X_OK) \
                and not os.environ.get("GAITKIT_PLOT_REEXEC"):
            os.environ["GAITKIT_PLOT_REEXEC"] = "1"
            os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON, os.path.abspath(script)] + sys.argv[1:])
        print(f"{tool}: matplotlib is not installed (scripts/setup installs python3-matplotlib)", file=sys.stderr)
        sys.exit(1)
    import matplotlib

    matplotlib.use("Agg")
