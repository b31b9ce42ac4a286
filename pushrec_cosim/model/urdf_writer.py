"""URDF text of the virtual human's tree (:mod:`pushrec_cosim.model.urdf_builder`).

Deterministic: floats are written with Python's shortest round-trip ``repr`` (so the
engines read back exactly the built numbers) and links/joints in the tree's
depth-first order. Every link gets an explicit ``<inertial>``; every revolute joint an
axis, limits (rad, N m, rad/s), passive damping (N m s/rad) and zero friction.
"""

from __future__ import annotations

from pushrec_cosim.model.joint_limits import VELOCITY_LIMIT_RAD_S
from pushrec_cosim.model.urdf_builder import Shape, VHTree


def _f(x: float) -> str:
    """Shortest round-trip decimal text of a float (no ``-0``)."""
    return repr(float(x) + 0.0)


def _vec(v) -> str:
    return " ".join(_f(x) for x in v)


def _geometry(s: Shape) -> str:
    if s.kind == "box":
        return f'<box size="{_vec(s.size)}"/>'
    if s.kind == "cylinder":
        return f'<cylinder radius="{_f(s.size[0])}" length="{_f(s.size[1])}"/>'
    return f'<sphere radius="{_f(s.size[0])}"/>'


def urdf_text(tree: VHTree, robot_name: str = "pushrec_vh") -> str:
    """The URDF of ``tree``: deterministic text (same tree, same bytes)."""
    by_name = {x.name: x for x in tree.links}
    lines = ['<?xml version="1.0"?>', f'<robot name="{robot_name}">']
    for link in tree.links:
        i = link.inertia_diag_kgm2
        lines += [f'  <link name="{link.name}">', "    <inertial>",
                  f'      <origin xyz="{_vec(link.com_local)}" rpy="0 0 0"/>',
                  f'      <mass value="{_f(link.mass_kg)}"/>',
                  f'      <inertia ixx="{_f(i[0])}" ixy="0" ixz="0" iyy="{_f(i[1])}" iyz="0" '
                  f'izz="{_f(i[2])}"/>', "    </inertial>"]
        for tag in ("visual", "collision"):
            for s in link.shapes:
                lines += [f"    <{tag}>", f'      <origin xyz="{_vec(s.xyz)}" rpy="0 0 0"/>',
                          f"      <geometry>{_geometry(s)}</geometry>", f"    </{tag}>"]
        lines.append("  </link>")
    for j in tree.joints:
        xyz = by_name[j.child].origin_world - by_name[j.parent].origin_world
        lines += [f'  <joint name="{j.name}" type="{j.kind}">',
                  f'    <parent link="{j.parent}"/>', f'    <child link="{j.child}"/>',
                  f'    <origin xyz="{_vec(xyz)}" rpy="0 0 0"/>']
        if j.limit is not None:
            lim = j.limit
            lines += [f'    <axis xyz="{_vec(lim.axis)}"/>',
                      f'    <limit lower="{_f(lim.lower_rad)}" upper="{_f(lim.upper_rad)}" '
                      f'effort="{_f(lim.effort_Nm)}" velocity="{_f(VELOCITY_LIMIT_RAD_S)}"/>',
                      f'    <dynamics damping="{_f(lim.damping_Nms_rad)}" friction="0"/>']
        lines.append("  </joint>")
    lines.append("</robot>")
    return "\n".join(lines) + "\n"
