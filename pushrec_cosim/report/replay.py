"""A run's 3D replay as one self-contained HTML page (``pushrec view``).

The page is meshcat's three.js viewer (``meshcat/viewer/dist/main.min.js`` of the installed
``meshcat`` package, inlined: nothing is downloaded when it is opened) and the scene of
:func:`~pushrec_cosim.report.replay_scene.build_scene` as meshcat commands (msgpack,
base64), replayed in order when the page loads. The animation is one clip on the
controller clock (one key per logged row); meshcat's "Animations" panel has play, pause,
reset, the time slider and the speed (``timeScale``); it plays once when the page opens, and
``page.html#t=0.3`` opens it paused at 0.3 s from the start. A caption says the run, its outcome,
the legend, and the time and phase (push, reflex, swing, post-step) as it plays.
``window.pushrecReplay`` holds the replay's facts (duration, frames, shapes) for tests; the
``<html>`` element's ``data-pushrec-loaded`` turns "1" once every command ran and
``data-pushrec-errors`` counts the page's script errors.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any

import numpy as np

from pushrec_cosim.errors import require_extra
from pushrec_cosim.report.replay_scene import Scene

#: Colours (RGB hex): the VH's left side, right side, middle; push, contact forces, COM, P.
COLOURS = {"left": 0x3b7dd8, "right": 0xe07b39, "middle": 0xb8b8b8, "push": 0xd62728,
           "force": 0x2ca02c, "com": 0xffd700, "P": 0xc51b8a, "ground": 0xd9d9d9,
           "slope": 0xdcb77e, "box": 0x9c8f7a, "predicted": 0xff7f0e, "landing": 0x1a9850}
_HIDDEN = [1e-4, 1e-4, 1e-4]


def _meshcat():
    return require_extra("meshcat", "3D replays (pushrec view) need meshcat", "view")


class _Commands:
    """meshcat commands, lowered and msgpack-encoded, in the order they run."""

    def __init__(self) -> None:
        mc = _meshcat()
        import umsgpack

        self.mc, self._pack = mc, umsgpack.packb
        self.items: list[str] = []

    def add(self, cmd: dict[str, Any]) -> None:
        self.items.append(base64.b64encode(self._pack(cmd)).decode())

    def obj(self, path: str, geometry, material) -> None:
        mc = self.mc
        self.add(mc.commands.SetObject(geometry, material, _path(mc, path)).lower())

    def line(self, path: str, points: np.ndarray, colour: int, loop: bool = False) -> None:
        g = self.mc.geometry
        cls = g.LineLoop if loop else g.Line
        obj = cls(g.PointsGeometry(np.asarray(points, np.float32).T),
                  g.LineBasicMaterial(color=colour, linewidth=2))
        self.add(self.mc.commands.SetObject(obj, path=_path(self.mc, path)).lower())

    def transform(self, path: str, M: np.ndarray) -> None:
        self.add(self.mc.commands.SetTransform(np.asarray(M, float),
                                               _path(self.mc, path)).lower())

    def prop(self, path: str, key: str, value: Any) -> None:
        self.add({"type": "set_property", "path": path, "property": key, "value": value})


def _path(mc, text: str):
    return mc.path.Path(tuple(x for x in text.split("/") if x))


def _pose(position: Any, R: np.ndarray | None = None) -> np.ndarray:
    M = np.eye(4)
    if R is not None:
        M[:3, :3] = R
    M[:3, 3] = position
    return M


_CYL_TO_Z = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])  # meshcat's y axis onto z


def _side(name: str) -> str:
    return "left" if name.startswith("left_") else "right" if name.startswith("right_") \
        else "middle"


def _track(name: str, kind: str, values: np.ndarray) -> dict[str, Any]:
    return {"name": f".{name}", "type": kind,
            "keys": [{"time": k, "value": [float(x) for x in v]}
                     for k, v in enumerate(np.asarray(values, float))]}


def _arrow_pose(tail: np.ndarray, vec: np.ndarray) -> tuple[np.ndarray, np.ndarray,
                                                             np.ndarray]:
    """Per frame: position, quaternion (x, y, z, w) taking +z onto ``vec``, scale."""
    import pinocchio as pin

    n = len(tail)
    quat, scale = np.zeros((n, 4)), np.tile(_HIDDEN, (n, 1))
    quat[:, 3] = 1.0
    for k in range(n):
        length = float(np.linalg.norm(vec[k]))
        if length < 1e-6:
            continue
        q = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), vec[k] / length)
        quat[k] = q.coeffs()
        scale[k] = [1.0, 1.0, length]
    return tail, quat, scale


def _camera(scene: Scene) -> tuple[np.ndarray, list[float]]:
    """(target, camera offset in meshcat's y-up camera frame) for this run.

    Looks at the middle of the COM path from the side of the stepping limb, 35 deg
    towards the motion, from 2.6 m and 22 deg above.
    """
    com = scene.com
    ends = [com[0, :2], com[-1, :2], *[p["P"][:2] for p in scene.plans]]
    lo, hi = np.min(ends, axis=0), np.max(ends, axis=0)
    target = np.array([*(0.5 * (lo + hi)), 0.6])
    motion = com[-1, :2] - com[0, :2]
    if scene.plans:
        motion = scene.plans[0]["P"][:2] - com[0, :2]
    d = motion / np.linalg.norm(motion) if np.linalg.norm(motion) > 1e-3 else np.array([0, 1.0])
    perp = np.array([d[1], -d[0]])
    limb = str(scene.info.get("limb") or "left_foot")
    if (perp[0] < 0) != limb.startswith("left"):
        perp = -perp
    a = np.radians(35.0)
    horiz = np.cos(a) * perp + np.sin(a) * d
    dist, el = 2.6, np.radians(22.0)
    off = np.array([*(np.cos(el) * dist * horiz), np.sin(el) * dist])
    return target, [float(off[0]), float(off[2]), float(-off[1])]  # world (x, y, z) -> y-up


def scene_commands(scene: Scene) -> _Commands:
    """The meshcat commands that draw and animate ``scene``."""
    cmds = _Commands()
    g = cmds.mc.geometry
    lam = g.MeshLambertMaterial
    cmds.prop("/Grid", "visible", False)
    for name, verts, inclined in scene.patches:
        faces = [[0, i, i + 1] for i in range(1, len(verts) - 1)]
        cmds.obj(f"/env/{name}", g.TriangularMeshGeometry(verts, faces),
                 lam(color=COLOURS["slope" if inclined else "ground"], opacity=0.9))
        cmds.line(f"/env/{name}_edge", verts, 0x707070, loop=True)
    for name, centre, size, R in scene.boxes:
        cmds.obj(f"/env/{name}", g.Box(size.tolist()), lam(color=COLOURS["box"]))
        cmds.transform(f"/env/{name}", _pose(centre, R))
    anims: list[dict[str, Any]] = []
    for s in scene.shapes:
        mat = lam(color=COLOURS[_side(s.name)])
        base = f"/vh/{s.name}"
        if s.kind == "box":
            cmds.obj(f"{base}/shape", g.Box(list(s.size)), mat)
        elif s.kind == "cylinder":
            cmds.obj(f"{base}/shape", g.Cylinder(s.size[1], s.size[0]), mat)
            cmds.transform(f"{base}/shape", _pose(np.zeros(3), _CYL_TO_Z))
        else:
            cmds.obj(f"{base}/shape", g.Sphere(s.size[0]), mat)
        anims.append({"path": base, "tracks": [_track("position", "vector3", s.position),
                                                _track("quaternion", "quaternion",
                                                       s.quaternion)]})
    for a in scene.arrows:
        colour = COLOURS["push" if a.name == "push" else "force"]
        base = f"/arrows/{a.name}"
        cmds.obj(f"{base}/shaft", g.Cylinder(0.8, 0.012), lam(color=colour))
        cmds.transform(f"{base}/shaft", _pose([0, 0, 0.4], _CYL_TO_Z))
        cmds.obj(f"{base}/head", g.Cylinder(0.2, radiusTop=0.0, radiusBottom=0.035),
                 lam(color=colour))
        cmds.transform(f"{base}/head", _pose([0, 0, 0.9], _CYL_TO_Z))
        pos, quat, scale = _arrow_pose(a.tail, a.vector)
        anims.append({"path": base, "tracks": [_track("position", "vector3", pos),
                                                _track("quaternion", "quaternion", quat),
                                                _track("scale", "vector3", scale)]})
    on_top = {"depthTest": False, "transparent": True}  # drawn last, seen through the VH
    cmds.obj("/com/ball", g.Sphere(0.04), lam(color=COLOURS["com"], **on_top))
    anims.append({"path": "/com/ball", "tracks": [_track("position", "vector3", scene.com)]})
    cmds.obj("/com/ground", g.Cylinder(0.004, 0.05), lam(color=0x333333))
    cmds.transform("/com/ground", _pose(np.zeros(3), _CYL_TO_Z))
    cmds.obj("/com/drop/line", g.Cylinder(1.0, 0.004), lam(color=0x333333))
    cmds.transform("/com/drop/line", _pose([0, 0, 0.5], _CYL_TO_Z))
    height = np.maximum(scene.com[:, 2] - scene.com_ground[:, 2], 1e-4)
    anims.append({"path": "/com/ground", "tracks": [_track("position", "vector3",
                                                            scene.com_ground + [0, 0, 0.003])]})
    anims.append({"path": "/com/drop", "tracks": [
        _track("position", "vector3", scene.com_ground),
        _track("scale", "vector3", np.column_stack([np.ones_like(height),
                                                    np.ones_like(height), height]))]})
    for i, p in enumerate(scene.plans):
        cmds.obj(f"/plan/{i}/P", g.Sphere(0.04), lam(color=COLOURS["P"], **on_top))
        cmds.transform(f"/plan/{i}/P", _pose(p["P"]))
        if p["sole"] is not None and len(p["sole"]) >= 3:
            cmds.line(f"/plan/{i}/sole", p["sole"] + 0.003 * np.array([0, 0, 1.0]),
                      COLOURS["P"], loop=True)
        if p["com_path"] is not None and len(p["com_path"]) >= 2:
            cmds.line(f"/plan/{i}/com_path", p["com_path"], COLOURS["predicted"])
    if scene.landing is not None and len(scene.landing):
        rgb = np.array([(COLOURS["landing"] >> k) & 0xFF for k in (16, 8, 0)]) / 255.0
        vertex_rgb = np.tile(rgb, (len(scene.landing), 1)).astype(np.float32).T
        pts = g.PointsGeometry((scene.landing + [0, 0, 0.004]).astype(np.float32).T,
                               color=vertex_rgb)  # meshcat's PointsMaterial: vertex colours
        cmds.add(cmds.mc.commands.SetObject(
            g.Points(pts, g.PointsMaterial(size=0.025, color=COLOURS["landing"])),
            path=_path(cmds.mc, "/plan/landing")).lower())
    dt = float(np.median(np.diff(scene.times))) if len(scene.times) > 1 else 0.01
    fps = 1.0 / dt
    cmds.add({"type": "set_animation", "path": "",
              "animations": [{"path": a["path"], "clip": {"fps": fps, "name": "default",
                                                          "tracks": a["tracks"]}}
                             for a in anims],
              "options": {"play": True, "repetitions": 1}})
    target, offset = _camera(scene)
    cmds.transform("/Cameras/default", _pose(target))
    cmds.prop("/Cameras/default/rotated/<object>", "position", offset)
    return cmds


def viewer_js() -> str:
    """The viewer bundle of meshcat (three.js included), from the installed package."""
    mc = _meshcat()
    return (Path(mc.viewer_assets_path()) / "dist" / "main.min.js").read_text(encoding="utf-8")


def _phase_js(scene: Scene) -> str:
    ev = scene.events
    t0 = float(scene.times[0]) if len(scene.times) else 0.0
    return json.dumps({"t0": t0, "events": ev, "limb": scene.info.get("limb")})


def replay_html(scene: Scene) -> str:
    """The self-contained HTML page of ``scene`` (module docstring)."""
    cmds = scene_commands(scene)
    js = viewer_js().replace("</script", "<\\/script")
    info = scene.info
    outcome = info.get("outcome") or ("recovered" if info.get("recovered") else "not recovered")
    reason = f" ({html.escape(str(info['fall_reason']))})" if info.get("fall_reason") else ""
    ps = "; ".join(f"P = ({', '.join(f'{x:+.2f}' for x in p['P'])}) m at t = {p['t_s']:.2f} s"
                   for p in scene.plans) or "no support change planned"
    f = info.get("push_force_N") or [0, 0, 0]
    facts = {"duration_s": float(scene.times[-1] - scene.times[0]) if len(scene.times) else 0,
             "frames": int(len(scene.times)), "shapes": len(scene.shapes),
             "plans": len(scene.plans), "commands": len(cmds.items)}
    legend = "".join(
        f'<span><i style="background:#{COLOURS[k]:06x}"></i>{html.escape(label)}</span>'
        for k, label in (("left", "VH left side"), ("right", "right side"),
                         ("push", "push (1 mm/N)"), ("force", "sole forces (1 mm/N)"),
                         ("com", "COM, line to its ground point"), ("P", "P and planned sole"),
                         ("predicted", "predicted COM path"))
        + ((("landing", "feasible landing P"),) if scene.landing is not None else ()))
    return _PAGE.format(
        title=html.escape(scene.title or "pushrec replay"), js=js,
        commands=json.dumps(cmds.items), facts=json.dumps(facts), phase=_phase_js(scene),
        outcome=html.escape(str(outcome)) + reason, plans=html.escape(ps), legend=legend,
        push=html.escape(f"push {np.linalg.norm(f):.0f} N on the {info.get('push_link')}, "
                         f"env {info.get('environment')}"))


_PAGE = """<!DOCTYPE html>
<html data-pushrec-errors="0" data-pushrec-loaded="0"><head><meta charset="utf-8">
<title>{title}</title>
<script>
window.pushrecErrors = [];
window.addEventListener("error", function (e) {{
  window.pushrecErrors.push(String(e.message));
  document.documentElement.dataset.pushrecErrors = String(window.pushrecErrors.length);
}});
</script>
<style>
body {{ margin: 0; font: 13px/1.35 system-ui, sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#pushrec-info {{ position: absolute; left: 10px; top: 10px; max-width: 32em; padding: 8px 10px;
  background: rgba(255,255,255,0.88); border-radius: 6px; color: #222; }}
#pushrec-info h1 {{ font-size: 15px; margin: 0 0 4px; }}
#pushrec-info .legend span {{ display: inline-block; margin-right: 10px; white-space: nowrap; }}
#pushrec-info .legend i {{ display: inline-block; width: 10px; height: 10px; margin-right: 4px;
  border-radius: 2px; vertical-align: middle; }}
#pushrec-time {{ font-size: 15px; font-weight: 600; margin-top: 4px; }}
</style></head>
<body>
<div id="meshcat-pane"></div>
<div id="pushrec-info"><h1>{title}</h1>
<div>{push}. Outcome: <b>{outcome}</b>.</div><div>{plans}</div>
<div class="legend">{legend}</div>
<div id="pushrec-time">t = 0.00 s</div>
<div>Play, pause and the time slider: the Animations panel (top right).</div></div>
<script>{js}</script>
<script>
(function () {{
  var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  var commands = {commands};
  function bytes(s) {{
    var b = atob(s), u = new Uint8Array(b.length);
    for (var i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);
    return u;
  }}
  for (var i = 0; i < commands.length; i++) viewer.handle_command_bytearray(bytes(commands[i]));
  viewer.gui.open();
  var start = /[?#&]t=([0-9.]+)/.exec(window.location.href);
  if (start && viewer.animator) {{  // page.html#t=0.3: paused at that time (s from the start)
    viewer.animator.pause();
    viewer.animator.seek(parseFloat(start[1]));
    viewer.animator.display_progress(parseFloat(start[1]));
  }}
  var ph = {phase};
  function phase(t) {{
    var e = ph.events;
    if (e.t_I !== undefined && t < e.t_I) return "standing";
    if (e.t_B !== undefined && t < e.t_B) return "push acting";
    if (e.t_BR !== undefined && t < e.t_BR) return "reflex";
    if (e.t_E !== undefined && t < e.t_E) return "swing of the " + (ph.limb || "limb");
    if (e.t_E !== undefined) return "after touch-down";
    return "";
  }}
  var label = document.getElementById("pushrec-time");
  function tick() {{
    var t = ph.t0 + (viewer.animator ? viewer.animator.time : 0);
    label.textContent = "t = " + t.toFixed(2) + " s  " + phase(t);
    requestAnimationFrame(tick);
  }}
  tick();
  window.pushrecViewer = viewer;
  window.pushrecReplay = Object.assign({facts}, {{loaded: true}});
  document.documentElement.dataset.pushrecLoaded = "1";
}})();
</script>
</body></html>
"""
