"""Matplotlib for the tools' figures (plot_stats.py, study_frame.py --plot, study_quantum.py
--plot). tools/setup.sh installs Debian's matplotlib and makes the project's .venv, whose
interpreter sees it; under an interpreter without it, require() runs the calling script again
with .venv/bin/python (before the script has done any work, when called first)."""
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def require(tool):
    """Returns when matplotlib imports; else runs the script again under the project's venv,
    or exits with a message naming `tool`."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        venv = os.path.join(ROOT, ".venv", "bin", "python")
        if os.path.exists(venv) and os.path.realpath(sys.executable) != os.path.realpath(venv):
            os.execv(venv, [venv] + sys.argv)
        sys.exit(f"{tool}: needs matplotlib: run tools/setup.sh (it installs Debian's and makes "
                 ".venv)")


def pyplot(tool):
    """matplotlib.pyplot with the file-only Agg backend."""
    require(tool)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
