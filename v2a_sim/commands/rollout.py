"""``v2a rollout``: one plan executed by the MuJoCo twin, beside the engine's verdict."""
from __future__ import annotations

from ._common import add_task_args, emit, params, targets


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
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise V2AError(f"--size must be WxH like 480x320, got {text!r}") from None
    return w, h


def run(args) -> int:
    from engine import tasks
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    from v2a_sim.sim.scene import load_scene
    scene = load_scene(args.scene)
    t = tasks.get(args.task)
    tg, pr = tasks.validate(t, targets(args.targets), params(args.param), len(scene.objects))
    ph = new(scene, args.meshes)
    rec = None
    if args.video:
        from v2a_sim.control.verdict.video import Recorder
        rec = Recorder(ph.twin, *_size(args.size))
    out = rollout(ph, t.name, tg, pr, args.plan, recorder=rec)
    if rec is not None:
        from v2a_sim.control.verdict.video import write
        out["video"] = {"path": args.video, "frames": len(rec.frames), "writer": write(rec.frames, args.video)}
        rec.close()
    emit(out)
    return 0
