"""``v2a rollout``: one plan executed by the MuJoCo twin, beside the engine's verdict.

Everything is checked before the twin is built: the scene (every field typed, finite, on the
table), the task and targets, the plan (a plan that does not parse gets the engine's parse
verdict, and the twin never moves), the video path (its folder must exist) and size.
"""
from __future__ import annotations

from ._common import add_task_args, emit, load_scene, out_file, params, targets

SIZE_MAX = (1280, 960)  # the twin's offscreen buffer (v2a_sim.sim.scene)


def register(sub) -> None:
    p = sub.add_parser("rollout", help="execute a plan physically; print symbolic and physical verdicts as JSON")
    add_task_args(p)
    p.add_argument("--plan", required=True, help="tokens separated by spaces, or a JSON list")
    p.add_argument("--video", metavar="OUT.mp4", help="also write an mp4 of the rollout (scene camera)")
    p.add_argument("--size", default="480x320", metavar="WxH", help="video frame size (default 480x320)")
    p.add_argument("--meshes", choices=("auto", "pack", "procedural"), help="mesh source (default auto)")
    p.set_defaults(func=run)


def _size(text: str) -> tuple:
    from engine.errors import V2AError
    parts = text.lower().split("x") if len(text) <= 12 else []
    if len(parts) != 2 or not all(v.isascii() and v.isdigit() for v in parts):
        raise V2AError(f"--size must be WxH like 480x320, got {text[:40]!r}")
    w, h = (int(v) for v in parts)
    if not (16 <= w <= SIZE_MAX[0] and 16 <= h <= SIZE_MAX[1]):
        raise V2AError(f"--size {w}x{h} is outside 16x16..{SIZE_MAX[0]}x{SIZE_MAX[1]}")
    return w, h


def _parse_verdict(t, tg, pr, plan, sym) -> dict:
    """The output of a plan that does not parse: the engine's verdict, for both sides."""
    return {"task": t.name, "targets": list(tg), "params": pr, "plan": plan,
            "symbolic": sym.as_dict(), "physical": sym.as_dict(), "agree": True,
            "steps": [], "facts": {}, "sim_s": 0.0, "wall_s": 0.0, "build_s": 0.0, "mj_steps": 0}


def run(args) -> int:
    from engine import checker, tasks
    from engine.errors import V2AError
    from engine.world import World
    scene = load_scene(args)
    t = tasks.get(args.task)
    tg, pr = tasks.validate(t, targets(args.targets), params(args.param), len(scene.objects))
    size = _size(args.size)
    if args.video:
        out_file(args.video, "--video")
    w = World(scene)
    sym = checker.check(w, args.plan, t.name, tg, pr)
    if sym.error == "parse":
        emit(_parse_verdict(t, tg, pr, args.plan, sym))
        return 0
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    from v2a_sim.control.errors import PhysFail
    try:
        ph = new(scene, args.meshes)
        rec = None
        if args.video:
            from v2a_sim.control.verdict.video import Recorder
            rec = Recorder(ph.twin, *size)
        out = rollout(ph, t.name, tg, pr, args.plan, recorder=rec, world=w)
    except PhysFail as exc:
        raise V2AError(f"scene {args.scene}: the twin cannot simulate it ({exc})") from None
    if rec is not None:
        from v2a_sim.control.verdict.video import write
        out["video"] = {"path": args.video, "frames": len(rec.frames), "writer": write(rec.frames, args.video)}
        rec.close()
    emit(out)
    return 0
