"""Property tests at the boundaries (hypothesis, bounded example counts so CI stays fast):
a scene record either loads or is one SceneError; a plan always gets a verdict, never an
exception, and the checker and the environment's token parser agree; a predictions line is
judged, never raised; the CLI exits 0 with JSON or 2 with one line. benchmarks/fuzz.py runs the
same boundaries at volume."""
import io
import json
import contextlib

from hypothesis import HealthCheck, given, settings, strategies as st
from muble_writer import scene as muble_scene

from engine import checker, scene as scene_mod, tokens
from engine.errors import ParseError, SceneError
from engine.world import World

FAST = settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))

json_leaf = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6), st.floats(allow_nan=True),
                      st.text(max_size=12))
json_value = st.recursive(json_leaf, lambda c: st.one_of(st.lists(c, max_size=4),
                                                         st.dictionaries(st.text(max_size=6), c, max_size=4)),
                          max_leaves=12)
FIELDS = ("file", "name", "shape", "size", "material", "colour", "3d_coords", "orientation", "bbox",
          "scale_factor", "weight_gt", "weight", "movability", "stackable", "stack_base", "pickupable", "rotation")
BASE = muble_scene(0)


@st.composite
def scene_records(draw):
    """A MuBlE file with some fields replaced by arbitrary JSON values (or removed)."""
    rec = json.loads(json.dumps(BASE))
    for _ in range(draw(st.integers(1, 4))):
        k = draw(st.integers(0, len(rec["objects"]) - 1))
        field = draw(st.sampled_from(FIELDS))
        if draw(st.booleans()):
            rec["objects"][k].pop(field, None)
        else:
            rec["objects"][k][field] = draw(json_value)
    if draw(st.integers(0, 9)) == 0:
        rec["relationships"] = draw(json_value)
    return rec


@FAST
@given(scene_records())
def test_scene_records_load_or_raise_one_scene_error(rec):
    try:
        s = scene_mod.from_record(rec)
    except SceneError as e:
        assert "\n" not in str(e)
        return
    for o in s.objects:  # what loads is physical
        assert all(map(lambda v: v == v and abs(v) < 10, (o.x, o.y, o.z, o.yaw)))
        assert all(0.001 <= e <= 1.0 for e in o.bbox) and o.aff.mass_g > 0


TOKEN_PIECES = st.sampled_from(["move::", "avoid::", "grasp::", "measure::", "move", "::", "INVALID", "release",
                                "0", "1", "3", "９", "²", "١", "00", "-", " ", "up", "soft", "weight"])
tokens_st = st.one_of(st.sampled_from(tokens.vocabulary(4)), st.lists(TOKEN_PIECES, max_size=4).map("".join),
                      st.text(max_size=8), json_leaf)
plans = st.one_of(st.lists(tokens_st, max_size=12), st.lists(tokens_st, max_size=12).map(
    lambda t: " ".join(map(str, t))), st.text(max_size=30), json_value.map(json.dumps))
WORLD = World(scene_mod.from_record(BASE))


@FAST
@given(plans, st.sampled_from([None, "pick_up", "open", "push_dir"]))
def test_every_plan_gets_a_verdict_and_one_grammar(plan, task):
    v = checker.check(WORLD, plan, task, (0,), {"direction": "left"} if task == "push_dir" else None)
    json.dumps(v.as_dict(), allow_nan=False)
    if isinstance(plan, list) and v.error == "parse" and v.step is not None:
        try:  # the environment (v2a_sim.envs) parses token by token with tokens.parse_token
            tokens.parse_token(plan[v.step], v.step, WORLD.n)
            raise AssertionError(f"checker refused {plan[v.step]!r}, parse_token took it")
        except ParseError:
            pass


@FAST
@given(st.lists(st.one_of(json_value, st.fixed_dictionaries({"id": json_leaf, "plan": json_value})), max_size=6))
def test_prediction_lines_are_judged_not_raised(records):
    from v2a_sim.evaluation import data
    p = data.parse_predictions(enumerate(records, 1))
    assert p.lines == len(records)


def _cli(argv):
    from v2a_sim import cli
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    return rc, out.getvalue(), err.getvalue()


@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
@given(scene_records(), plans.filter(lambda p: isinstance(p, str) and "\x00" not in p))
def test_cli_check_exits_0_with_json_or_2_with_one_line(tmp_path_factory, rec, plan):
    f = tmp_path_factory.mktemp("fz") / "scene.json"
    f.write_text(json.dumps(rec))
    rc, out, err = _cli(["check", "--scene", str(f), "--task", "pick_up", "--targets", "0", "--plan", plan])
    if rc == 0:
        json.loads(out, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    else:
        assert rc == 2 and out == ""
        line, = err.strip().splitlines()
        assert line.startswith("v2a: error: ") and str(f) in line
