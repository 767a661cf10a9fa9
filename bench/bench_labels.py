"""Offline label matching for unseen targets: sentence embeddings against the string-similarity baseline.

Two quality measures, both top-1 accuracy of the nearest table entry:

* held-out aliases: each alias of the table (``lorry`` -> truck) is queried with that alias removed
  from the index, so the matcher must find its target from the other phrases;
* unseen targets: a hand-labelled list of words not in the table, each with the entries a searcher
  would accept (``canoe`` -> kayak or boat).

Also times the model load and the per-query latency (index embedded beforehand). Run: ``.venv/bin/python bench/bench_labels.py``.
"""

from __future__ import annotations

import time

from lmpath.labels.similarity import EmbeddingMatcher, Matcher, StringMatcher, load_minilm
from lmpath.labels.table import load_table

UNSEEN: dict[str, set[str]] = {
    "minivan": {"van", "car"},
    "suv": {"car", "truck", "van"},
    "canoe": {"kayak", "boat"},
    "fishing boat": {"boat"},
    "paddle board": {"kayak"},
    "toddler": {"child"},
    "teenager": {"child", "person"},
    "pedestrian": {"person"},
    "mountain biker": {"cyclist", "bicycle"},
    "hang glider": {"glider", "paraglider"},
    "airliner": {"aircraft"},
    "elk": {"deer", "moose"},
    "pig": {"wild boar", "livestock"},
    "lamb": {"sheep"},
    "stallion": {"horse"},
    "motorhome": {"caravan"},
    "hot air balloon": {"balloon"},
    "sleeping bag": {"tent", "backpack"},
    "mountaineer": {"climber", "hiker"},
    "snowmobile": {"motorcycle", "car"},
}


def score(matcher: Matcher) -> tuple[float, float, float, list[str]]:
    """(held-out alias accuracy, unseen-target accuracy, ms per unseen query, misses)."""
    table = load_table()
    index = table.index
    hits = 0
    for alias, target in table.aliases.items():
        held_out = tuple(row for row in index if row[0] != alias)
        hits += matcher.nearest(alias, held_out)[0].target == target
    matcher.nearest("warm-up", index)  # the embedding matcher embeds the full index once here
    t0 = time.perf_counter()
    found = {q: matcher.nearest(q, index)[0].target for q in UNSEEN}
    ms = (time.perf_counter() - t0) / len(UNSEEN) * 1e3
    misses = [f"{q}->{t}" for q, t in found.items() if t not in UNSEEN[q]]
    return hits / len(table.aliases), 1 - len(misses) / len(UNSEEN), ms, misses


def main() -> None:
    t0 = time.perf_counter()
    model = load_minilm()
    load_s = time.perf_counter() - t0
    rows = [("string (baseline)", StringMatcher()), ("embedding MiniLM", EmbeddingMatcher(model))]
    table = load_table()
    print(
        f"table: {len(table.targets)} targets, {len(table.aliases)} aliases; model load {load_s:.1f} s"
    )
    print(
        f"{'matcher':<20} {'held-out aliases':>16} {'unseen targets':>15} {'ms/query':>9}  misses"
    )
    for name, matcher in rows:
        alias_acc, unseen_acc, ms, misses = score(matcher)
        print(f"{name:<20} {alias_acc:>16.0%} {unseen_acc:>15.0%} {ms:>9.2f}  {', '.join(misses)}")
    print(f"(n = {len(table.aliases)} aliases, {len(UNSEEN)} unseen targets)")


if __name__ == "__main__":
    main()
