"""pyoptc's main job on the shipped 7-DOF arm: cross-check C++ vs CasADi, plan a reach with IPOPT,
verify it in C++, execute it under computed torque with a 10 % mass error, decompose its torques,
and write the pictures, a GIF and an interactive HTML page (see pyoptc/cli/demo.py).

    bash run.sh demo                 (or .venv/bin/python examples/demo.py [--out DIR], or: pyoptc demo)
"""
import sys

from pyoptc.cli import main

if __name__ == "__main__":
    sys.exit(main(["demo", *sys.argv[1:]]))
