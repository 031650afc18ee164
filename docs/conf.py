"""Sphinx configuration of pyoptc's documentation (build: ``bash scripts/build_docs.sh``).

The pages are Markdown (MyST); the API reference is written from the docstrings by
``docs/reference.py`` when the build starts; the tutorials (``docs/tutorials/*.py``) are run by
sphinx-gallery at every build, so a tutorial that no longer runs fails the build. It configures
only; it must not change the package.
"""
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import reference  # noqa: E402

import pyoptc  # noqa: E402

project = "pyoptc"
author = "the pyoptc developers"
release = version = pyoptc.__version__
extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.mathjax", "sphinx_gallery.gen_gallery"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "tutorials/README.txt", "generated/**/*.ipynb", "generated/**/*.py",
                    "generated/**/*.zip", "generated/**/*.json"]
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
html_theme = "furo"
html_title = f"pyoptc {release}"
autodoc_member_order = "bysource"
autodoc_default_options = {"exclude-members": "__init__, __new__"}
suppress_warnings = ["config.cache"]  # (sphinx-gallery's options hold functions; harmless)

# The tutorials: every file of docs/tutorials is executed (a failure or a warning fails -W builds).
sphinx_gallery_conf = {
    "examples_dirs": str(HERE / "tutorials"),
    "gallery_dirs": str(HERE / "generated" / "tutorials"),
    "filename_pattern": r"/",  # (execute every file, not only plot_*)
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "matplotlib_animations": False,
    "show_memory": False,
}
os.environ.setdefault("MPLBACKEND", "Agg")

reference.write_pages(HERE / "generated" / "api")


def plain_docstring(app, what, name, obj, options, lines):
    """pyoptc's docstrings are plain text (sizes such as (nv,), |v| for norms, aligned lists): shown
    as written, in a literal block, not parsed as reStructuredText."""
    text = [line for line in lines]
    while text and not text[-1].strip():
        text.pop()
    if text:
        lines[:] = ["::", ""] + ["   " + line for line in text] + [""]


STUBS = reference.stub_signatures(Path(pyoptc.__file__).parent / "_core.pyi")


def stub_signature(app, what, name, obj, options, signature, return_annotation):
    """The C++ core's signatures from its type stubs (ArrayLike, NDArray[float64]), not pybind11's
    (``object``)."""
    if getattr(obj, "__module__", None) == "pyoptc._core" or ".Model." in name or ".ModelBuilder." in name:
        key = name.split(".", 1)[1] if name.startswith("pyoptc.") else name
        if key in STUBS and what in ("function", "method"):
            return STUBS[key]
    return None


def setup(app):
    app.connect("autodoc-process-docstring", plain_docstring)
    app.connect("autodoc-process-signature", stub_signature)
