"""``pyoptc info ROBOT.urdf``: the kinematic tree as the model sees it (after fixed joints are
merged), its sizes, masses, frames and the warnings of loading (pyoptc.model.summary says them). It
loads and prints; it must not parse the URDF itself."""
from __future__ import annotations

from ..model.summary import describe, text
from .common import Output, json_option, load_model


def register(subparsers, parents) -> None:
    p = subparsers.add_parser(
        "info", parents=parents, help="print a URDF's tree, sizes, masses and frames",
        description="Load a URDF and print its tree (joint name, type, axis, limits, child link and its mass), "
        "nq / nv, the total mass, the frames and the warnings of loading.")
    p.add_argument("urdf", help="URDF file")
    p.add_argument("--floating-base", action="store_true", help="add a free-flyer root joint")
    json_option(p)
    p.set_defaults(func=run)


def run(args) -> int:
    out = Output(args)
    model, _ = load_model(args.urdf, args.floating_base)
    d = describe(model)
    out.say(f"{args.urdf}: {text(model)}")
    out.summary = {"urdf": args.urdf, **d}
    out.finish()
    return 0
