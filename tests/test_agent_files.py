"""Damaged, foreign and mismatched agent files: one line naming the file and what is wrong (a
``ValueError``; ``navrl eval`` exits 2), never a traceback and never a silent evaluation."""

import json
import os
import random
import re
import zipfile

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from navrl.agents.agent_file import AgentPolicy, read_meta, resolve_agent, shipped_agents
from navrl.eval.test_sets import TestCase, TestSet, save_test_set

LONG = os.environ.get("HYPOTHESIS_PROFILE") == "long"
FUZZ = settings(
    max_examples=300 if LONG else 12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
SOURCE = shipped_agents()["ppo-zero"]
OTHER = shipped_agents()["ppo-local-ahead"]
SMALL_SET = TestSet(
    name="small",
    env_id="navrl/RoughTerrain-v0",
    env_options={"terrain": {"size_m": 60.0}, "pool": {"seed": 9, "size": 2}},
    cases=(TestCase(0, (20.0, 20.0, 0.0), (32.0, 25.0)),),
)


def _rewrite(path, **members):
    """A copy of the shipped ppo-zero agent with some members replaced (bytes)."""
    with zipfile.ZipFile(SOURCE) as source, zipfile.ZipFile(path, "w") as copy:
        for info in source.infolist():
            copy.writestr(info, members.get(info.filename.replace(".", "_"), source.read(info.filename)))
    return path


def _meta(**changes):
    meta = json.loads(zipfile.ZipFile(SOURCE).read("navrl.json"))
    return json.dumps({**meta, **changes}).encode()


def _one_line_naming(err, path):
    message = str(err)
    assert "\n" not in message and str(path) in message, message
    return message


@pytest.mark.parametrize(
    ("name", "members", "pattern"),
    [
        ("navrl-json-null", {"navrl_json": b"null"}, r"its navrl.json holds None, not a JSON object"),
        ("navrl-json-number", {"navrl_json": b"5"}, r"its navrl.json holds 5, not a JSON object"),
        ("navrl-json-not-json", {"navrl_json": b"{env_id"}, r"its navrl.json is not JSON"),
        ("navrl-json-env-id-number", {"navrl_json": _meta(env_id=5)}, r"'env_id' in its navrl.json is 5, not a string"),
        ("navrl-json-unknown-algo", {"navrl_json": _meta(algo="")},
         r"'algo' in its navrl.json: unknown algorithm ''; known: a2c, "),
        ("random-policy-pth", {"policy_pth": random.Random(0).randbytes(4096)},
         r"\(policy.pth or another .pth member\) are not"),
        ("another-agents-policy-pth", {"policy_pth": zipfile.ZipFile(OTHER).read("policy.pth")},
         r"its weights \(policy.pth\) do not fit its model: another agent's\?"),
    ],
)  # fmt: skip
def test_a_damaged_agent_file_is_one_line_naming_it(tmp_path, name, members, pattern):
    path = _rewrite(tmp_path / f"{name}.zip", **members)
    with pytest.raises(ValueError, match=pattern) as err:
        AgentPolicy(path)
    _one_line_naming(err.value, path)


def test_a_half_truncated_agent_file_is_called_truncated(tmp_path):
    """Regression: it was 'a zip file but not a navrl agent' (the zip found was policy.pth's, stored inside)."""
    data = SOURCE.read_bytes()
    for cut in (len(data) // 2, len(data) - 100, 30):
        path = tmp_path / f"cut-{cut}.zip"
        path.write_bytes(data[:cut])
        with pytest.raises(ValueError, match=r"is (truncated or damaged|corrupt or not an agent)") as err:
            AgentPolicy(path)
        _one_line_naming(err.value, path)


def test_agent_with_no_name_says_so():
    """Regression: ``agent:`` said 'agent file . does not exist'."""
    with pytest.raises(
        ValueError, match=r"an agent needs a name or a file \(agent:NAME or agent:PATH\); shipped: .*ppo"
    ):
        resolve_agent("")
    from navrl.policies import make_policy

    with pytest.raises(ValueError, match=r"an agent needs a name or a file"):
        make_policy("agent:")


@pytest.mark.parametrize(
    ("name", "meta", "pattern"),
    [
        ("other-env", {"env_id": "navrl/Moose-v0"}, r"was trained for navrl/Moose-v0, not for navrl/RoughTerrain-v0"),
        ("unregistered-env", {"env_id": "navrl/Nowhere-v9"}, r"was trained for navrl/Nowhere-v9, not for"),
        ("other-observations", {"observation_space": "Box(-1.0, 1.0, (3,), float32)"},
         r"was trained on observations Box\(-1.0, 1.0, \(3,\), float32\)"),
    ],
)  # fmt: skip
def test_navrl_eval_refuses_a_mismatched_agent_with_exit_2(tmp_path, capsys, name, meta, pattern):
    """Regression: these were evaluated with exit 0 (evaluate() did not call AgentPolicy.check_env)."""
    from navrl.cli import main

    agent = _rewrite(tmp_path / f"{name}.zip", navrl_json=_meta(**meta))
    save_test_set(SMALL_SET, tmp_path / "small.json")
    args = ["eval", "--policy", f"agent:{agent}", "--test-set", str(tmp_path / "small.json")]
    assert main([*args, "--out", str(tmp_path / "report")]) == 2
    err = capsys.readouterr().err.strip()
    assert re.search(pattern, err) and len(err.splitlines()) == 1, err
    assert not (tmp_path / "report").exists()  # nothing evaluated, nothing written


def test_navrl_eval_names_a_damaged_agent_file_in_one_line_with_exit_2(tmp_path, capsys):
    from navrl.cli import main

    agent = _rewrite(tmp_path / "null.zip", navrl_json=b"null")
    assert main(["eval", "--policy", f"agent:{agent}", "--out", str(tmp_path / "report")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"navrl eval: error: agent file {agent}: its navrl.json holds None, not a JSON object"


JSON = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=8), inner, max_size=3),
    max_leaves=8,
)


@FUZZ
@given(data=st.data())
def test_fuzzed_agent_files_load_or_fail_in_one_line_naming_the_file(tmp_path, data):
    """Truncations, flipped bytes and arbitrary navrl.json values: the file loads, or a one-line ValueError names it."""
    original = SOURCE.read_bytes()
    kind = data.draw(st.sampled_from(["truncate", "flip", "meta", "meta-field"]))
    path = tmp_path / "fuzzed.zip"
    if kind == "truncate":
        path.write_bytes(original[: data.draw(st.integers(0, len(original) - 1))])
    elif kind == "flip":
        damaged = bytearray(original)
        for at in data.draw(st.lists(st.integers(0, len(original) - 1), min_size=1, max_size=8)):
            damaged[at] ^= data.draw(st.integers(1, 255))
        path.write_bytes(bytes(damaged))
    elif kind == "meta":
        _rewrite(path, navrl_json=json.dumps(data.draw(JSON)).encode())
    else:
        field = data.draw(st.sampled_from(["env_id", "sensing", "algo", "observation_space"]))
        _rewrite(path, navrl_json=_meta(**{field: data.draw(JSON)}))
    try:
        agent = AgentPolicy(path)
    except ValueError as err:
        _one_line_naming(err, path)
    else:
        assert read_meta(path) == agent.meta  # a flip that missed everything that matters


def test_a_resumed_runs_wall_time_sums_its_parts():
    """``time/elapsed_s`` restarts at each resume: the exported record sums each part's last value."""
    from navrl.agents.agent_file import wall_seconds

    assert wall_seconds([1.0, 2.0, 3.0]) == 3.0
    assert wall_seconds([5.0, 10.0, 2.0, 4.0]) == 14.0
    assert wall_seconds([5.0, 10.0, 2.0, 4.0, 1.0]) == 15.0
