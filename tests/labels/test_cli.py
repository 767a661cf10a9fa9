from __future__ import annotations

import json
import logging
from collections.abc import Iterator
from pathlib import Path

import pytest
from click.testing import CliRunner

from lmpath.cli import main
from lmpath.cli.app import cli
from lmpath.cli.labels import default_cache_dir, label_params
from lmpath.labels import load_table
from lmpath.params import LabelParams
from tests.labels.llm_server import LLMServer, Reply, chat

KEY = "sk-cli-SECRET-abcdef"
ANSWER = json.dumps(
    {
        "labels": [
            {"label": "marina", "weight": 0.8, "rationale": "moored"},
            {"label": "sea", "weight": 0.6, "rationale": "sailing"},
        ]
    }
)


@pytest.fixture(autouse=True)
def _restore_lmpath_logger() -> Iterator[None]:
    # The CLI group configures the "lmpath" logger; leave it as it was for the other tests.
    logger = logging.getLogger("lmpath")
    level, handlers = logger.level, list(logger.handlers)
    yield
    logger.setLevel(level)
    logger.handlers[:] = handlers


@pytest.fixture
def env(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    """A clean environment: no OpenAI settings, the cache under tmp_path."""
    for name in ("OPENAI_API_KEY", "OPENAI_BASE_URL"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    return {"XDG_CACHE_HOME": str(tmp_path / "xdg")}


def run(args: list[str], env: dict[str, str]) -> tuple[int, str, str]:
    res = CliRunner().invoke(cli, args, env=env)
    if res.exception and not isinstance(res.exception, SystemExit):
        raise res.exception
    return res.exit_code, res.stdout, res.stderr


def test_json_lists_label_weight_rationale(env: dict[str, str]) -> None:
    code, out, _ = run(["labels", "car", "--json", "--n", "3"], env)
    assert code == 0
    rows = json.loads(out)
    expected = load_table().targets["car"][:3]
    assert [r["label"] for r in rows] == [lab.label for lab in expected]
    assert [r["weight"] for r in rows] == [lab.weight for lab in expected]
    assert all(set(r) == {"label", "weight", "rationale"} for r in rows)


def test_text_output_names_the_source(env: dict[str, str]) -> None:
    code, out, _ = run(["labels", "hiker", "--n", "2"], env)
    assert code == 0
    lines = out.splitlines()
    assert "from offline" in lines[0] and len(lines) == 3 and "trail" in lines[1]


def test_override(env: dict[str, str]) -> None:
    code, out, _ = run(["labels", "car", "--labels", "beach, road=0.5,", "--json"], env)
    assert code == 0
    assert json.loads(out) == [
        {"label": "beach", "weight": 1.0, "rationale": "given by the user"},
        {"label": "road", "weight": 0.5, "rationale": "given by the user"},
    ]


def test_openai_from_env_with_cache(
    llm_server: LLMServer, env: dict[str, str], tmp_path: Path
) -> None:
    llm_server.script = [chat(ANSWER)]
    env = {**env, "OPENAI_BASE_URL": llm_server.url, "OPENAI_API_KEY": KEY}
    args = ["-v", "labels", "sailboat", "--llm", "openai", "--model", "m1", "--json"]
    code, out, err = run(args, env)
    assert code == 0, err
    assert [r["label"] for r in json.loads(out)] == ["marina", "sea"]
    assert llm_server.seen[0].headers["Authorization"] == f"Bearer {KEY}"
    assert llm_server.seen[0].body["model"] == "m1"
    cached = list((tmp_path / "xdg" / "lmpath" / "labels").iterdir())
    assert len(cached) == 1 and KEY not in cached[0].read_text()
    # Second run: from the cache, the server is not asked again.
    code, out2, err2 = run(args[:-1], env)
    assert code == 0 and "from cache:openai:m1@" in out2 and len(llm_server.seen) == 1
    assert KEY not in out + err + out2 + err2


def test_no_cache_asks_every_time(
    llm_server: LLMServer, env: dict[str, str], tmp_path: Path
) -> None:
    llm_server.script = [chat(ANSWER), chat(ANSWER)]
    args = ["labels", "boat", "--llm", "openai", "--base-url", llm_server.url, "--no-cache"]
    assert run(args, env)[0] == 0 and run(args, env)[0] == 0
    assert len(llm_server.seen) == 2
    assert not (tmp_path / "xdg").exists()


def test_config_file_and_explicit_cache_dir(
    llm_server: LLMServer, env: dict[str, str], tmp_path: Path
) -> None:
    cfg = tmp_path / "p.toml"
    cfg.write_text(f"[labels]\nllm = 'openai'\nbase_url = '{llm_server.url}'\nn_labels = 1\n")
    llm_server.script = [chat(ANSWER)]
    code, out, _ = run(
        ["labels", "boat", "--config", str(cfg), "--cache-dir", str(tmp_path / "c")], env
    )
    assert code == 0 and out.count("\n") == 2
    assert len(list((tmp_path / "c").iterdir())) == 1


def test_main_turns_a_label_error_into_exit_2(
    llm_server: LLMServer,
    env: dict[str, str],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    llm_server.script = [Reply(401, {"error": {"message": "invalid key"}})]
    monkeypatch.setenv("OPENAI_API_KEY", KEY)
    with pytest.raises(SystemExit) as exc:
        main(["labels", "car", "--llm", "openai", "--base-url", llm_server.url, "--no-cache"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("lmpath: error: HTTP 401") and err.count("\n") == 1
    assert llm_server.url in err and KEY not in err


def test_main_bad_override_and_bad_option(
    env: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    for argv in (["labels", "car", "--labels", "road=7"], ["labels", "car", "--llm", "gpt5"]):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
    err = capsys.readouterr().err.splitlines()
    assert "road=7" in err[0] and "gpt5" in err[1]


def test_default_cache_dir_follows_xdg(env: dict[str, str], tmp_path: Path) -> None:
    assert default_cache_dir() == tmp_path / "xdg" / "lmpath" / "labels"


def test_label_params_precedence(env: dict[str, str], monkeypatch: pytest.MonkeyPatch) -> None:
    base = LabelParams(base_url="http://config/v1", cache_dir="/from/config", n_labels=2)
    monkeypatch.setenv("OPENAI_BASE_URL", "http://env/v1")
    p = label_params(base, base_url="http://option/v1", labels="road, lawn,")
    assert p.base_url == "http://option/v1" and p.override == ("road", "lawn")
    assert p.cache_dir == "/from/config" and p.n_labels == 2
    assert label_params(base).base_url == "http://env/v1"
    monkeypatch.delenv("OPENAI_BASE_URL")
    assert label_params(base).base_url == "http://config/v1"
    assert label_params(base, no_cache=True).cache_dir is None
    assert label_params(LabelParams()).cache_dir == str(default_cache_dir())


def test_a_weak_match_is_warned_on_stderr(env: dict[str, str]) -> None:
    code, _, err = run(["labels", "qwertyuiop", "--similarity", "string"], env)
    assert code == 0 and "warning: no close match for the target 'qwertyuiop'" in err


def test_an_overlong_target_is_a_user_error(
    env: dict[str, str], capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.cli.runner import run_cli

    code, _, err = run_cli(["labels", "x" * 10_000], capsys)
    assert code == 2 and "10,000 characters long" in err and len(err.strip().splitlines()) == 1
