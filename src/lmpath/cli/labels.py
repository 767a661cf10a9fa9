"""``lmpath labels WORD``: show the context labels a target expands to.

The CLI is where the environment is read: ``OPENAI_BASE_URL`` and ``OPENAI_API_KEY`` for the
``openai`` backend, ``XDG_CACHE_HOME`` for the default cache folder (``~/.cache/lmpath/labels``).
"""

from __future__ import annotations

import dataclasses
import json
import os
from pathlib import Path

import click

from lmpath.cli.app import cli, echo_warnings
from lmpath.cli.options import config_option, env, load_params, split_labels
from lmpath.labels import get_labels, label_sources
from lmpath.labels.similarity import SIMILARITIES
from lmpath.params import LabelParams, Params
from lmpath.progress import tqdm_progress


def default_cache_dir() -> Path:
    """Where the CLI keeps LLM answers: ``$XDG_CACHE_HOME/lmpath/labels`` or ``~/.cache/...``."""
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "lmpath" / "labels"


def label_params(
    base: LabelParams,
    *,
    llm: str | None = None,
    model: str | None = None,
    base_url: str | None = None,
    n_labels: int | None = None,
    labels: str | None = None,
    similarity: str | None = None,
    timeout_s: float | None = None,
    cache_dir: str | None = None,
    no_cache: bool = False,
) -> LabelParams:
    """``base`` with the CLI's label options applied (None keeps the setting).

    ``base_url`` falls back to ``$OPENAI_BASE_URL``, then to the config; the cache folder to the
    config's, then to :func:`default_cache_dir`; ``no_cache`` switches the cache off.
    """
    chosen = (
        Params(labels=base)
        .replace(
            "labels",
            llm=llm,
            model=model,
            base_url=base_url or env("OPENAI_BASE_URL"),
            n_labels=n_labels,
            override=split_labels(labels),
            similarity=similarity,
            timeout_s=timeout_s,
        )
        .labels
    )
    cache = None if no_cache else (cache_dir or chosen.cache_dir or str(default_cache_dir()))
    return dataclasses.replace(chosen, cache_dir=cache)


@cli.command("labels")
@click.argument("word")
@click.option(
    "--llm", type=click.Choice(label_sources.names()), help="Label source (default: offline)."
)
@click.option("--model", help="LLM model name (default gpt-4o-mini).")
@click.option("--base-url", help="OpenAI-compatible API root, e.g. http://localhost:11434/v1.")
@click.option("--n", "n_labels", type=click.IntRange(1, 12), help="How many labels (default 4).")
@click.option("--labels", "override", help='Use these labels: "parking lot,road=0.5".')
@click.option("--similarity", type=click.Choice(SIMILARITIES), help="Matching of unseen targets.")
@click.option(
    "--timeout",
    "timeout_s",
    type=click.FloatRange(min=0, min_open=True),
    help="Per-request timeout (s, default 30).",
)
@click.option("--cache-dir", type=click.Path(file_okay=False), help="Where LLM answers are kept.")
@click.option("--no-cache", is_flag=True, help="Neither read nor write cached answers.")
@config_option
@click.option(
    "--json", "as_json", is_flag=True, help="Print a JSON list of {label, weight, rationale}."
)
def labels_command(
    word: str,
    llm: str | None,
    model: str | None,
    base_url: str | None,
    n_labels: int | None,
    override: str | None,
    similarity: str | None,
    timeout_s: float | None,
    cache_dir: str | None,
    no_cache: bool,
    config_path: Path | None,
    as_json: bool,
) -> None:
    """Show the overhead-visible context labels WORD expands to (car -> parking lot, road, ...)."""
    base = load_params(config_path).labels
    params = label_params(
        base,
        llm=llm,
        model=model,
        base_url=base_url,
        n_labels=n_labels,
        labels=override,
        similarity=similarity,
        timeout_s=timeout_s,
        cache_dir=cache_dir,
        no_cache=no_cache,
    )
    result = get_labels(word, params, api_key=env("OPENAI_API_KEY"), progress=tqdm_progress)
    echo_warnings(result.warnings)
    if as_json:
        rows = [
            {"label": x.label, "weight": x.weight, "rationale": x.rationale} for x in result.labels
        ]
        click.echo(json.dumps(rows, indent=2))
        return
    click.echo(f"{result.target!r} -> {len(result.labels)} label(s) from {result.source}")
    width = max(len(x.label) for x in result.labels)
    for x in result.labels:
        click.echo(f"  {x.weight:4.2f}  {x.label:<{width}}  {x.rationale}".rstrip())
