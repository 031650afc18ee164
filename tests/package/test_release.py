"""What a release is made of: one version, written once (pyoptc/_version.py, read by pyproject.toml
through scikit-build-core's regex provider), that the installed distribution reports."""
import importlib.metadata
import re

import pyoptc


def test_the_installed_distribution_has_the_package_version():
    assert importlib.metadata.version("pyoptc") == pyoptc.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+([ab]\d+|rc\d+|\.post\d+|\.dev\d+)?", pyoptc.__version__)

