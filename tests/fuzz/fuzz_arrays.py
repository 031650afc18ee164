"""Fuzz the array arguments of every public function with atheris (see tests/fuzz/README.md).

Each input picks a function, a model (fixed base, floating base, no joints) and, per array
argument, a shape (right, wrong, 0-length or 1e6-row batches), a dtype, a byte order, a memory
layout (strided, Fortran order, negative strides, unaligned) and values (NaN, inf, huge, tiny).

Failures: a crash of the process (libFuzzer writes the input to tests/fuzz/crashes/), an exception
other than ValueError / TypeError, and an accepted call whose result differs from the same call
on plain float64 copies of its arguments, or that accepted a non-finite or complex value
(silently wrong numbers). Those are written to tests/fuzz/findings-arrays/<kind>.txt (one example
per kind and function), or raised with FUZZ_FINDINGS=fail.
"""
import os
import sys
import warnings

import atheris

with atheris.instrument_imports(include=["pyoptc"]):
    import numpy as np
    import pyoptc
    import pyoptc.models

FINDINGS = os.environ.get("FUZZ_FINDINGS_DIR", os.path.join(os.path.dirname(__file__), "findings-arrays"))
ARM = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))
MODELS = [ARM, pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"), floating_base=True),
          pyoptc.Model.from_urdf('<robot name="r"><link name="base"/></robot>')]
DTYPES = ["<f8", ">f8", "<f4", ">f4", "f2", "i1", "<i4", ">i8", "u1", "?", "c16", "O", "U3", "M8[D]", "g"]
SPECIAL = [np.nan, np.inf, -np.inf, 1e300, -1e300, 1e-320, 0.0, -0.0, 1e154, 1e155]


def _values(fdp, shape):
    x = np.array([fdp.ConsumeRegularFloat() if fdp.ConsumeBool() else 0.1 * (k % 7 - 3)
                  for k in range(min(int(np.prod(shape)), 64))] or [0.0])
    x = np.resize(x, shape)
    if x.size and fdp.ConsumeIntInRange(0, 3) == 0:
        x.flat[fdp.ConsumeIntInRange(0, x.size - 1)] = SPECIAL[fdp.ConsumeIntInRange(0, len(SPECIAL) - 1)]
    return x


def _array(fdp, n):
    """An array-like meant as a (n,) vector or an (N, n) batch, often malformed."""
    kind = fdp.ConsumeIntInRange(0, 15)
    if kind == 0:
        return fdp.PickValueInList([None, 1.0, "abc", b"\x00", [], [[]], [1.0, [2.0]], {}, object(), 1 + 2j])
    rows = fdp.PickValueInList([None, None, 0, 1, 3, 7, 1_000_000 if fdp.ConsumeIntInRange(0, 40) == 0 else 2])
    cols = n if fdp.ConsumeIntInRange(0, 4) else fdp.PickValueInList([0, n + 1, max(n - 1, 0), 1])
    shape = (cols,) if rows is None else (rows, cols)
    if fdp.ConsumeIntInRange(0, 10) == 0:
        shape = fdp.PickValueInList([(), (1, cols, 1), (cols, 1), (2, 2, cols)])
    x = _values(fdp, shape)
    dtype = fdp.PickValueInList(DTYPES) if fdp.ConsumeIntInRange(0, 2) == 0 else "<f8"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            x = x.astype(dtype) if dtype not in ("U3", "M8[D]", "O") else np.array(x.astype("<i8"), dtype=dtype)
        except (ValueError, TypeError, OverflowError):
            pass
    layout = fdp.ConsumeIntInRange(0, 6)
    if layout == 1 and x.ndim:  # strided view of a larger array
        big = np.zeros((x.shape[0] * 2,) + x.shape[1:], dtype=x.dtype)
        big[::2] = x
        x = big[::2]
    elif layout == 2 and x.ndim == 2:
        x = np.asfortranarray(x)
    elif layout == 3 and x.ndim:
        x = x[::-1]
    elif layout == 4 and x.dtype.kind == "f" and x.size:  # unaligned: from a byte buffer at offset 1
        raw = np.zeros(x.nbytes + 1, np.uint8)
        raw[1:] = np.ascontiguousarray(x).view(np.uint8).ravel()
        x = raw[1:].view(x.dtype).reshape(x.shape)
    elif layout == 5:
        x = x.tolist()
    elif layout == 6 and x.ndim == 1:
        x = tuple(x.tolist())
    return x


def _canonical(x):
    """The same values as plain float64 (None when they have no float64 meaning)."""
    if x is None:  # (an optional argument's default)
        return x
    if isinstance(x, np.ndarray) and x.dtype.kind == "c":
        return None if np.any(x.imag != 0) else np.array(x.real, dtype=np.float64, order="C")
    if isinstance(x, np.ndarray) and x.dtype.kind in "MmOUS" and x.size:
        return None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            return np.array(x, dtype=np.float64, order="C")
    except Exception:
        return None


def _calls(model, frame):
    nq, nv = model.nq, model.nv
    q0 = np.zeros(nq)
    if model.floating_base:
        q0[6] = 1.0

    def driven(controller):  # (a controller is compared by what it does)
        return pyoptc.simulate(model, q0, dt=1e-3, steps=2, controller=controller).tau

    return {  # name: (function, sizes of the array arguments)
        "rnea": (lambda q, v, a: pyoptc.rnea(model, q, v, a), (nq, nv, nv)),
        "rnea_fext": (lambda q, v, a, w: pyoptc.rnea(model, q, v, a, fext={frame: w}), (nq, nv, nv, 6)),
        "aba": (lambda q, v, t: pyoptc.aba(model, q, v, t), (nq, nv, nv)),
        "crba": (lambda q: pyoptc.crba(model, q), (nq,)),
        "gravity": (lambda q: pyoptc.gravity(model, q), (nq,)),
        "nonlinear_effects": (lambda q, v: pyoptc.nonlinear_effects(model, q, v), (nq, nv)),
        "frame_pose": (lambda q: pyoptc.frame_pose(model, q, frame), (nq,)),
        "frame_jacobian": (lambda q: pyoptc.frame_jacobian(model, q, frame, "local"), (nq,)),
        "kinetic_energy": (lambda q, v: pyoptc.kinetic_energy(model, q, v), (nq, nv)),
        "potential_energy": (lambda q: pyoptc.potential_energy(model, q), (nq,)),
        "center_of_mass": (lambda q: pyoptc.center_of_mass(model, q), (nq,)),
        "simulate": (lambda q, v, t: pyoptc.simulate(model, q, v, dt=1e-3, steps=2, torque=t).q, (nq, nv, nv)),
        "simulate_batch": (lambda q, v: pyoptc.simulate_batch(model, q, v, dt=1e-3, steps=1, threads=2).q, (nq, nv)),
        "PD": (lambda q, kp: driven(pyoptc.control.PD(model, q, kp=kp)), (nq, nv)),
        "ComputedTorque": (lambda q, a: driven(pyoptc.control.ComputedTorque(model, q, a_ref=a)), (nq, nv)),
        "copy_with": (lambda d, g: model.copy_with(damping=d, gravity=g).damping, (nv, 3)),
        "add_link": (lambda axis, com, inertia: _built(axis, com, inertia), (3, 3, 3)),
        "symbolic_rnea": (lambda q, v, a: _symbolic().rnea(model, q, v, a), (nq, nv, nv)),
        "symbolic_frame_pose": (lambda q: _symbolic().frame_pose(model, q, frame), (nq,)),
    }


def _symbolic():
    import pyoptc.symbolic

    return pyoptc.symbolic


def _built(axis, com, inertia):
    b = pyoptc.ModelBuilder()
    b.add_link("l", parent="base", joint="revolute", axis=axis, com=com, mass=1.0, inertia=inertia)
    m = b.build()
    return np.concatenate([pyoptc.crba(m, [0.3]).ravel(), pyoptc.rnea(m, [0.3], [0.1], [0.2])])


def _finding(kind, name, args, detail):
    if os.environ.get("FUZZ_FINDINGS") == "fail":
        raise RuntimeError(f"{kind} in {name}: {detail}")
    os.makedirs(FINDINGS, exist_ok=True)
    path = os.path.join(FINDINGS, f"{kind}-{name}.txt")
    if not os.path.exists(path):
        with open(path, "w") as f:
            f.write(f"{detail}\n")
            for a in args:
                f.write(f"{type(a).__name__} {getattr(a, 'dtype', '')} {getattr(a, 'shape', '')} "
                        f"{getattr(a, 'strides', '')} {np.array2string(np.asarray(a, dtype=object).ravel()[:12])}\n")


def _same(x, y):
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    return x.shape == y.shape and np.array_equal(x, y, equal_nan=True)


def TestOneInput(data):
    fdp = atheris.FuzzedDataProvider(data)
    model = MODELS[fdp.ConsumeIntInRange(0, len(MODELS) - 1)]
    calls = _calls(model, model.frame_names[-1])
    name = fdp.PickValueInList(sorted(calls))
    function, sizes = calls[name]
    if name == "copy_with" and model.nv == 0:  # (known segfault, fixed in expose_model.cpp by the other
        return                                 #  half of issue 10: repro hardening/copy_with_zero_dof.py)
    args = [_array(fdp, n) for n in sizes]
    if os.environ.get("FUZZ_VERBOSE"):  # (replaying a crash: what is about to be called)
        print(name, model, [(type(a).__name__, getattr(a, "dtype", ""), np.shape(a) if not isinstance(a, object.__class__) else "")
                            for a in args], file=sys.stderr, flush=True)
    try:
        got = function(*args)
    except (ValueError, TypeError):
        return
    plain = [_canonical(a) for a in args]
    if any(p is None and a is not None for p, a in zip(plain, args)):
        _finding("accepted-non-float", name, args, "accepted an argument with no float64 meaning")
        return
    if any(p is not None and not np.all(np.isfinite(p)) for p in plain):
        _finding("accepted-non-finite", name, args, "accepted a NaN or inf argument")
        return
    try:
        ref = function(*plain)
    except (ValueError, TypeError) as e:
        _finding("refused-plain-copy", name, args, f"accepted, but refused its float64 copy: {e}")
        return
    if not _same(got, ref):
        _finding("differs-from-plain-copy", name, args, "result differs from the call on float64 copies")


def main():
    atheris.Setup(sys.argv, TestOneInput)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
