"""Fuzz the loaders of files from other people with atheris (see tests/fuzz/README.md): model states
(Model.from_state, through JSON as a problem file holds them), problem descriptions (JSON and YAML,
Problem.from_dict) and study files (Study.from_dict). Not part of the test suite.

An input is the first byte choosing the loader and a seed, then bytes driving structure-aware
mutations of the seed's parsed form (a leaf replaced by an odd value: a huge or negative integer,
2**31, a bool, a string, null, NaN, a nested list; a key deleted; a list shortened, lengthened or
repeated), written back as JSON or YAML text and read as a received file is (pyoptc._files'
bounded parsers); a few inputs are the raw bytes themselves.

What counts as a failure (libFuzzer writes the input to tests/fuzz/crashes/): a crash, an input
running > 10 s, or any exception but ValueError (the loaders' documented error) from reading; for a
model state that loads, any algorithm whose result at a finite state is not finite without a
ValueError.
"""
import copy
import json
import sys
import warnings

import atheris

with atheris.instrument_imports(include=["pyoptc"]):
    import numpy as np
    import pyoptc
    import pyoptc.models
    from pyoptc._files import bounded_json, bounded_yaml
    from pyoptc.ocp import Problem
    from pyoptc.studies import Study

ARM = pyoptc.models.path("two_link_arm")
ODD = [2**31, -2**31 - 1, 2**63, -1, 0, 1, True, False, None, "inf", "nan", "x", "", 1e308, -1e308, 1e-320,
       float("nan"), float("inf"), [], {}, [[1.0]], [0.0, 0.0, 0.0], 0.5, -0.5, 1e50, 1e51]


def _states():
    b = pyoptc.ModelBuilder("base", mass=1.0, com=[0, 0, 0], inertia=np.eye(3) * 0.01)
    b.add_link("ball", "base", joint="spherical", xyz=[0, 0, 0.1], mass=0.5, com=[0, 0, 0.1], inertia=np.eye(3) * 1e-3)
    b.add_link("l2", "ball", joint="prismatic", axis=[1, 0, 0], xyz=[0.2, 0, 0], mass=0.2, lower=0, upper=0.1)
    return [json.loads(json.dumps(m.to_state(), default=str)) for m in (
        pyoptc.Model.from_urdf(ARM), pyoptc.Model.from_urdf(ARM, floating_base=True), pyoptc.models.human_arm(),
        b.build())]


STATES = _states()
PROBLEM = (Problem(pyoptc.Model.from_urdf(ARM), N=4, T=1.0).start(np.zeros(2)).goal(np.array([0.3, 0.2]))
           .minimize_effort())
PROBLEMS = [json.loads(json.dumps(PROBLEM.to_dict())),
            {"robot": {"urdf": open(ARM).read()}, "N": 4, "T": 1.0, "start": {"q": [0, 0]}, "goal": {"q": [0.3, 0.2]},
             "costs": {"effort": 1.0}}]
STUDIES = [{"problem": PROBLEMS[1], "sweep": {"product": {"N": [3, 4], "goal.q.0": [0.1, 0.2]}, "list": [{}, {"T": 2.0}]}}]


def _leaves(node, path=()):
    yield path
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(node, list):
        for k, v in enumerate(node):
            yield from _leaves(v, path + (k,))


def _mutate(doc, fdp):
    doc = copy.deepcopy(doc)
    for _ in range(fdp.ConsumeIntInRange(1, 4)):
        paths = [p for p in _leaves(doc) if p]
        if not paths:
            return doc
        path = paths[fdp.ConsumeIntInRange(0, len(paths) - 1)]
        parent = doc
        for key in path[:-1]:
            parent = parent[key]
        key, what = path[-1], fdp.ConsumeIntInRange(0, 9)
        if what <= 4:
            parent[key] = ODD[fdp.ConsumeIntInRange(0, len(ODD) - 1)]
        elif what == 5 and isinstance(parent, dict):
            del parent[key]
        elif what == 6 and isinstance(parent[key], list) and parent[key]:
            parent[key] = parent[key][:-1]
        elif what == 7 and isinstance(parent[key], list) and parent[key]:
            parent[key] = parent[key] + parent[key][-1:] * fdp.ConsumeIntInRange(1, 3)
        elif what == 8 and isinstance(parent[key], (int, float)) and not isinstance(parent[key], bool):
            parent[key] = parent[key] * fdp.ConsumeRegularFloat()
        else:
            parent[key] = fdp.ConsumeUnicode(8)
    return doc


def _text(doc, yaml_text: bool) -> str:
    if yaml_text:
        import yaml

        return yaml.safe_dump(doc)
    return json.dumps(doc)


def _evaluate(model):
    q = np.zeros(model.nq)
    for start in model.quaternion_indices if hasattr(model, "quaternion_indices") else ():
        q[start + 3] = 1.0
    v = np.linspace(-1.0, 1.0, model.nv)
    for f in (lambda: pyoptc.rnea(model, q, v, v), lambda: pyoptc.aba(model, q, v, v), lambda: pyoptc.crba(model, q)):
        try:
            out = f()
        except ValueError:
            continue
        if not np.all(np.isfinite(out)):
            raise RuntimeError("a model state that loads gives non-finite dynamics at a finite state")


def check(kind: int, doc, yaml_text: bool):
    text = _text(doc, yaml_text)
    try:
        d = bounded_yaml(text) if yaml_text else bounded_json(text)
        if kind == 0:
            model = pyoptc.Model.from_state(d)
        elif kind == 1:
            if not isinstance(d, dict):
                raise ValueError("not a mapping")
            Problem.from_dict(d)
            return
        else:
            if not isinstance(d, dict):
                raise ValueError("not a mapping")
            Study.from_dict(d).problems()
            return
    except ValueError:
        return
    _evaluate(model)


def TestOneInput(data):
    fdp = atheris.FuzzedDataProvider(data)
    kind = fdp.ConsumeIntInRange(0, 2)
    yaml_text = fdp.ConsumeBool()
    seeds = (STATES, PROBLEMS, STUDIES)[kind]
    seed = seeds[fdp.ConsumeIntInRange(0, len(seeds) - 1)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        if fdp.ConsumeIntInRange(0, 19) == 0:  # raw bytes as a file's text
            raw = fdp.ConsumeUnicode(4096)
            try:
                (bounded_yaml if yaml_text else bounded_json)(raw)
            except ValueError:
                pass
            return
        check(kind, _mutate(seed, fdp), yaml_text)


def main():
    for f in (check, _mutate, _evaluate):  # (features: which mutation, which loader, refused or loaded)
        atheris.instrument_func(f)
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
