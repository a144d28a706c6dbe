import pytest

from engine import tokens
from engine.errors import ParseError


def test_every_vocabulary_token_round_trips():
    for tok in tokens.vocabulary(6)[:-1]:
        op, arg = tokens.parse_token(tok, 0, 6)
        assert tokens.fmt(op, arg) == tok


@pytest.mark.parametrize("plan,tok,pos", [
    ("move::0 move::dwn", "move::dwn", 1),
    (["move::0", "grasp::firm"], "grasp::firm", 1),
    ("move::9", "move::9", 0),
    ("move::01", "move::01", 0),
    ("release INVALID", "INVALID", 1),
    ("avoid::-1", "avoid::-1", 0),
])
def test_parse_errors_name_token_and_position(plan, tok, pos):
    with pytest.raises(ParseError) as e:
        tokens.parse(plan, n_objects=3)
    assert e.value.token == tok and e.value.position == pos
    assert repr(tok) in str(e.value) and f"token {pos}" in str(e.value)


def test_plan_forms_agree():
    a = tokens.parse("move::1 move::down grasp::hard", 3)
    b = tokens.parse('["move::1", "move::down", "grasp::hard"]', 3)
    c = tokens.parse(["move::1", "move::down", "grasp::hard"], 3)
    assert a == b == c


def test_invalid_alone_is_the_empty_plan():
    assert tokens.parse("INVALID") == ()
    assert tokens.is_invalid(["INVALID"]) and not tokens.is_invalid(["INVALID", "release"])


def test_non_string_token_is_a_parse_error():
    with pytest.raises(ParseError):
        tokens.parse([3, "release"])
