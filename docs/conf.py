"""Sphinx configuration: numpydoc API pages, the problem-file reference generated from the readers,
and gallery figures made by running the examples at build time (matplotlib's plot directive)."""
import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("PERIODIC_OCP_COMPILE", "0")     # no background C compilation during a build
os.environ.setdefault("MPLBACKEND", "Agg")
os.chdir(ROOT)                                         # the examples use problems/*.toml paths

project = "periodic_ocp"
author = "periodic_ocp developers"
copyright = "periodic_ocp developers"
release = version = "0.1.0"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "matplotlib.sphinxext.plot_directive",
]
autosummary_generate = True
autodoc_default_options = {"members": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
plot_include_source = True
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 90)]
plot_working_directory = str(ROOT)
html_theme = "pydata_sphinx_theme"
html_title = "periodic_ocp"
html_static_path = []
exclude_patterns = ["_build"]
suppress_warnings = ["config.cache"]


def _write_reference(app):
    """docs/_generated/problem_files.rst from the validators (periodic_ocp.reference)."""
    from periodic_ocp.reference import reference_rst

    out = Path(app.srcdir) / "_generated"
    out.mkdir(exist_ok=True)
    text = reference_rst()
    f = out / "problem_files.rst"
    if not f.exists() or f.read_text() != text:
        f.write_text(text)


def setup(app):
    app.connect("builder-inited", _write_reference)
