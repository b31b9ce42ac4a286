"""``pushrec model info [--json]``: the virtual human's dof, mass, stature, COM, joints, soles."""

from __future__ import annotations

import argparse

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
    """``pushrec model env``: an environment's surfaces and contact patches."""
    from pushrec_cosim.model.environment import load_environment

    env = load_environment(args.environment)
    patches = [{"name": p.name, "normal": p.normal_world.round(9).tolist(), "mu": p.mu,
                "vertices": p.vertices_world.round(9).tolist()} for p in env.contact_patches()]
    if args.json:
        print_json({"name": env.name, "description": env.description, "file": env.file,
                    "surfaces": [s.model_dump() for s in env.surfaces], "patches": patches})
        return 0
    print(f"{env.name}: {env.description} ({env.file})")
    for p in patches:
        print(f"  {p['name']:<14} normal {p['normal']}  mu {p['mu']}  "
              f"{len(p['vertices'])} vertices")
    return 0
