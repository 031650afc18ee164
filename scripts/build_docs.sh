#!/usr/bin/env bash
# Build the documentation site (Sphinx, docs/) into build/docs/html: the API reference written from
# the docstrings (docs/reference.py), the guides, and the tutorials (docs/tutorials/*.py) executed.
# Warnings are errors. Needs the docs extra: pip install .[docs] (or run.sh's .venv plus
# `.venv/bin/python -m pip install sphinx furo myst-parser sphinx-gallery`).
#   bash scripts/build_docs.sh [PYTHON]     (default: .venv/bin/python, else python3)
set -euo pipefail
cd "$(dirname "$0")/.."
py="${1:-}"
if [ -z "$py" ]; then if [ -x .venv/bin/python ]; then py=.venv/bin/python; else py=python3; fi; fi
rm -rf docs/generated docs/sg_execution_times.rst build/docs
MPLBACKEND=Agg "$py" -m sphinx -W --keep-going -b html -d build/docs/doctrees docs build/docs/html
echo "docs: build/docs/html/index.html"
