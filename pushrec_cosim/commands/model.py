"""``pushrec model info|env|urdf``: the virtual human, an environment's patches, the URDF."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pushrec_cosim.cli import print_json


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``pushrec model info`` and ``pushrec model env`` to the sub-command parsers."""
    p = sub.add_parser("model", help="the virtual human model")
    msub = p.add_subparsers(dest="model_command", metavar="ACTION", required=True)
    info = msub.add_parser("info", help="dof, mass, stature, COM height, joints, soles")
    info.add_argument("--json", action="store_true", help="one JSON object on stdout")
    info.set_defaults(func=run_info)
    env = msub.add_parser("env", help="an environment's surfaces and contact patches")
    env.add_argument("environment", help="env1, env2 (studies/environments) or a TOML path")
    env.add_argument("--json", action="store_true", help="one JSON object on stdout")
    env.set_defaults(func=run_env)
    urdf = msub.add_parser("urdf", help="write the VH's URDF (primitive shapes, no meshes)")
    urdf.add_argument("--out", type=Path, required=True, metavar="FILE",
                      help="the URDF file to write (e.g. vh.urdf)")
    urdf.add_argument("--json", action="store_true", help="one JSON object on stdout")
    urdf.set_defaults(func=run_urdf)


def run_info(args: argparse.Namespace) -> int:
    """``pushrec model info``: the virtual human's dof, mass, stature, joints and soles."""
    from pushrec_cosim.model.vh import model_info

    info = model_info()
    if args.json:
        print_json(info)
        return 0
    print(f"virtual human: {info['dof']} dof, {info['mass']:.3f} kg, "
          f"stature {info['stature']:.3f} m, standing COM {info['com_height']:.3f} m")
    for s in info["soles"]:
        print(f"  sole {s['name']}: {s['length']:.3f} x {s['width']:.3f} m at {s['position']}")
    print(f"  {len(info['joints'])} revolute joints:")
    for j in info["joints"]:
        print(f"    {j['name']:<24} [{j['lower']:+.2f}, {j['upper']:+.2f}] rad, "
              f"|tau| <= {j['effort']:.0f} N m")
    return 0


def run_env(args: argparse.Namespace) -> int:
    """``pushrec model env``: an environment's surfaces, contact patches and start.

    The patches are the ones the planner gets: cut by the solids standing on them
    (``clipped_by``; ``base_name`` is the uncut patch), vertices in world, m.
    """
    from pushrec_cosim.model.environment import load_environment
    from pushrec_cosim.model.start_state import check_start_state

    env = load_environment(args.environment)  # refuses a start the VH cannot stand in
    start = check_start_state(env)
    patches = [{"name": p.name, "base_name": p.base_name or p.name,
                "clipped_by": list(p.clipped_by), "normal": p.normal_world.round(9).tolist(),
                "mu": p.mu, "vertices": p.vertices_world.round(9).tolist()}
               for p in env.contact_patches()]
    if args.json:
        print_json({"name": env.name, "description": env.description, "file": env.file,
                    "surfaces": [s.model_dump() for s in env.surfaces],
                    "solids": [s.model_dump() for s in env.solids], "patches": patches,
                    "start": {"supports": start.supports, "mu": start.mu}})
        return 0
    print(f"{env.name}: {env.description} ({env.file})")
    print(f"  start: {', '.join(f'{k} on {v}' for k, v in start.supports.items())}, "
          f"mu {start.mu:g}")
    for p in patches:
        cut = f"  cut by {', '.join(p['clipped_by'])}" if p["clipped_by"] else ""
        normal = "[" + ", ".join(f"{x:+.3f}" for x in p["normal"]) + "]"
        print(f"  {p['name']:<14} normal {normal}  mu {p['mu']}{cut}")
        for v in p["vertices"]:
            print(f"      ({v[0]:+.3f}, {v[1]:+.3f}, {v[2]:+.3f})")
    return 0


def run_urdf(args: argparse.Namespace) -> int:
    """``pushrec model urdf --out FILE``: the generated VH's URDF, written atomically.

    The file is self-contained (boxes, cylinders and spheres; no mesh files): Pinocchio
    loads it with a free-flyer root as the 45-dof, 79 kg model ``model info`` describes.
    """
    from pushrec_cosim.model.vh import build_vh, model_info
    from pushrec_cosim.study.outdir import check_out_file
    from pushrec_cosim.study.store import write_atomic

    out = check_out_file(args.out, key="--out")
    vh = build_vh()
    out.parent.mkdir(parents=True, exist_ok=True)
    write_atomic(out, vh.urdf().encode())
    info = model_info(vh)
    if args.json:
        print_json({"urdf": str(out), "dof": info["dof"], "mass": info["mass"],
                    "joints": len(info["joints"]), "links": len(vh.link_names)})
    else:
        sys.stderr.write(f"wrote {out}: {info['dof']} dof (free flyer + "
                         f"{len(info['joints'])} revolute joints), {info['mass']:.3f} kg\n")
    return 0
