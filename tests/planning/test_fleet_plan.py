from __future__ import annotations

import numpy as np
import pytest

from lmpath.errors import ConfigError
from lmpath.planning.detection import expected_time_cyclic, expected_time_looks
from lmpath.planning.fleet_exact import exact_multi_latency
from lmpath.planning.fleet_plan import _evaluate, plan_fleet


def _points(seed: int, n: int, shape: float = 0.7) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    xy = rng.uniform(0, 1000, (n, 2))
    xy[0] = 0
    t = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) / 10 + 2.0
    np.fill_diagonal(t, 0)
    w = rng.gamma(shape, size=n)
    w[0] = 0
    return t, w / w.sum()


def test_perfect_detection_without_battery_is_multi_latency() -> None:
    t, w = _points(0, 10)
    fp = plan_fleet(t, w, [0, 0], seed=0)
    assert fp.expected_time_s == pytest.approx(exact_multi_latency(t, w, [0, 0]).objective)
    assert fp.n_missions == 2 and fp.battery_s is None


@pytest.mark.parametrize("objective", ["horizon", "cyclic"])
def test_plan_objective_is_the_exact_one_and_sorties_fit(objective: str) -> None:
    t, w = _points(1, 50)
    fp = plan_fleet(t, w, [0, 0], battery_s=400.0, swap_s=60.0, p_detect=0.8, restarts=2,
                    objective=objective)  # type: ignore[arg-type]  # fmt: skip
    cells, when = fp.looks(t)
    assert set(cells.tolist()) == set(range(1, 50))
    if objective == "horizon":
        assert fp.expected_time_s == pytest.approx(expected_time_looks(cells, when, w, 0.8))
    else:  # the plan repeats once the last drone has landed and swapped its battery
        cycle = (
            max(float(a[-1] + b[-1]) for a, b in zip(fp.takeoff_s, fp.duration_s, strict=True))
            + 60.0
        )
        ref = expected_time_cyclic(cells, when, w, 0.8, cycle)
        assert fp.expected_time_s == pytest.approx(ref) and fp.objective == "cyclic"
    for take, dur in zip(fp.takeoff_s, fp.duration_s, strict=True):
        assert (dur <= 400.0 + 1e-9).all()
        assert np.allclose(take[1:], np.cumsum(dur + 60.0)[:-1])
    for d in fp.sorties:
        for o in d:
            assert len(o) and not (o[1:] == o[:-1]).any()


def test_planning_for_misses_looks_again_where_it_pays() -> None:
    t, w = _points(2, 60, shape=0.2)  # a peaked prior: a few cells hold most of the mass
    aware = plan_fleet(t, w, [0], p_detect=0.6, restarts=2, time_limit_s=20, objective="horizon")
    unaware = plan_fleet(t, w, [0], p_detect=1.0, restarts=2, time_limit_s=10)
    c_u, t_u = unaware.looks(t)
    j_unaware = expected_time_looks(c_u, t_u, w, 0.6)
    cells, _ = aware.looks(t)
    assert len(cells) > 59  # some cells are photographed twice
    assert aware.expected_time_s < 0.95 * j_unaware


def test_a_cheaper_candidate_is_returned_and_a_bad_one_ignored() -> None:
    t, w = _points(3, 30)
    fp = plan_fleet(t, w, [0], restarts=1, time_limit_s=0.05)
    # the best order here is the plan itself; a reversed one is worse and must not be taken
    worse = [[fp.sorties[0][0][::-1]]]
    again = plan_fleet(t, w, [0], restarts=1, time_limit_s=0.05, candidates=[worse])
    assert again.source == "search" and again.expected_time_s == fp.expected_time_s
    # an exact optimum on a small instance beats any short search: it is taken as is
    t2, w2 = _points(4, 9)
    best = exact_multi_latency(t2, w2, [0, 0])
    cand = [[r] for r in best.routes]
    got = plan_fleet(t2, w2, [0, 0], restarts=1, time_limit_s=0.01, candidates=[cand])
    assert got.expected_time_s == pytest.approx(best.objective)
    # a candidate that breaks the battery is not taken
    long = [[np.arange(1, 30)]]
    tight = plan_fleet(t, w, [0], battery_s=300.0, restarts=1, time_limit_s=1, candidates=[long])
    assert tight.source == "search" and all((d <= 300 + 1e-9).all() for d in tight.duration_s)


@pytest.mark.parametrize("seed", [5, 6, 7])
def test_the_aware_plan_started_from_the_unaware_one_never_loses_under_j_inf(seed: int) -> None:
    t, w = _points(seed, 40, shape=0.3)
    for battery in (None, 500.0):
        unaware = plan_fleet(t, w, [0, 0], battery_s=battery, swap_s=60, restarts=2, seed=seed)
        base = [list(d) for d in unaware.sorties]
        aware = plan_fleet(t, w, [0, 0], battery_s=battery, swap_s=60, p_detect=0.7, restarts=2,
                           seed=seed, time_limit_s=6, candidates=[base])  # fmt: skip
        un = plan_fleet(t, w, [0, 0], battery_s=battery, swap_s=60, p_detect=0.7, restarts=1,
                        time_limit_s=0.01, candidates=[base])  # fmt: skip
        # ``un`` prices the unaware plan (its own short search is worse or equal)
        assert aware.expected_time_s <= un.expected_time_s + 1e-9
        cells, _ = aware.looks(t)
        assert set(cells.tolist()) == set(range(1, 40))


def test_j_inf_matches_a_monte_carlo_of_the_repeated_plan() -> None:
    rng = np.random.default_rng(0)
    p = np.array([0.5, 0.3, 0.2])
    cells = np.array([0, 1, 0, 2])
    tau = np.array([1.0, 3.0, 4.0, 6.0])
    pd, cycle = 0.6, 9.0
    n = 200_000
    target = rng.choice(3, size=n, p=p)
    found = np.full(n, np.inf)
    for r in range(40):  # cycles: (1 - 0.6)^40 is nothing
        for c, t0 in zip(cells, tau, strict=True):
            hit = (target == c) & ~np.isfinite(found) & (rng.random(n) < pd)
            found[hit] = t0 + r * cycle
    mc, se = found.mean(), found.std() / np.sqrt(n)
    assert expected_time_cyclic(cells, tau, p, pd, cycle) == pytest.approx(mc, abs=4 * se)
    assert np.isinf(expected_time_cyclic(cells[:2], tau[:2], p, pd, cycle))  # cell 2 never seen


def test_repeats_after_never_finds_a_target_later_than_the_unaware_plan() -> None:
    """Flown once, common random numbers: no target is found later than by the P = 1 plan."""
    from lmpath.planning.footprint_looks import ground_targets, look_model
    from lmpath.simulation.fleet_sim import simulate_fleet
    from tests.planning.test_footprint_looks import SPEED, _lattice, _route

    nodes, g, p, t = _lattice(moved=True)
    lm = look_model(nodes, g, 0.0, (10.0, 10.0))
    un = plan_fleet(t, p, [0], time_limit_s=0.5, seed=0, restarts=1)
    aw = plan_fleet(t, p, [0], p_detect=0.6, time_limit_s=1.0, seed=0, restarts=1, looks=lm,
                    repeats="after", base=[list(d) for d in un.sorties])  # fmt: skip
    o_un, o_aw = np.concatenate(un.sorties[0]), np.concatenate(aw.sorties[0])
    assert len(o_aw) > len(o_un) and o_aw[: len(o_un)].tolist() == o_un.tolist()
    assert aw.expected_time_s < _evaluate(
        t, p, np.array([0]), [list(un.sorties[0])], 0.6, None, 120.0, "cyclic", lm
    )
    tg = ground_targets(g[1:], p[1:], 5000, rng=50)
    kw = {"speed_m_s": SPEED, "footprint_m": (10.0, 10.0), "p_detect": 0.6, "rng": 3}
    a = simulate_fleet([(_route(nodes, o_aw), 0.0)], tg, **kw).times_s  # type: ignore[arg-type]
    b = simulate_fleet([(_route(nodes, o_un), 0.0)], tg, **kw).times_s  # type: ignore[arg-type]
    assert (a <= b).all()  # inf (never found) only where the unaware plan misses too
    assert np.isfinite(a).sum() > np.isfinite(b).sum()  # and the tail finds more of them


def test_repeats_must_be_known() -> None:
    t = np.array([[0, 1], [1, 0]], float)
    with pytest.raises(ConfigError, match="repeats"):
        plan_fleet(t, np.array([0, 1.0]), [0], p_detect=0.5, repeats="later")  # type: ignore[arg-type]


def test_no_node_copy_search_above_expand_max(monkeypatch: pytest.MonkeyPatch) -> None:
    import lmpath.planning.fleet_plan as fpm

    t, w = _points(1, 8)
    calls: list[int] = []
    real = fpm.expand_looks

    def spy(*a: object, **k: object) -> object:
        calls.append(1)
        return real(*a, **k)  # type: ignore[arg-type]

    monkeypatch.setattr(fpm, "expand_looks", spy)
    plan_fleet(t, w, [0], p_detect=0.7, time_limit_s=0.4, restarts=1)
    assert calls == [1]
    monkeypatch.setattr(fpm, "EXPAND_MAX", 5)
    fp = plan_fleet(t, w, [0], p_detect=0.7, time_limit_s=0.4, restarts=1)
    assert calls == [1] and np.isfinite(fp.expected_time_s)
