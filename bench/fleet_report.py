"""Printing for ``bench/fleet.py``: its per-row lines, the P < 1 summary and the per-scene table.

Split out of ``bench/fleet.py`` (which plans and flies the rows); the figures are the same.
"""

from __future__ import annotations

from typing import Any

PRIOR_TARGETS = 3000
SIMG_SEEDS = 4  # detection draws of the prior-target check (3000 targets each)


def _line(r: dict[str, Any]) -> str:
    s = "-" if r["battery_s"] is None else f"{r['battery_s']:.0f}"
    return (
        f"| {r['scene']} | {r['m']} | {r['uavs']} | {s} | {r['p_detect']} | {r['sorties']} | "
        f"{'search' if r['source'] == 'search' else 'split-cov'} | "
        f"{r['J_lmpath']:.0f} | {r['J_unaware']:.0f} | {r['J_split_cov']:.0f} | "
        f"{r['Jh_lmpath']:.0f} | {r['Jh_unaware']:.0f} | {r['photos']} | "
        f"{r['J_lmpath'] / r['J_split_cov']:.3f} | {r['sim_lmpath']:.0f} | {r['sim_unaware']:.0f} | "
        f"{r['sim_split-cov']:.0f} | {r['simc_lmpath']:.0f} | {r['simc_unaware']:.0f} | "
        f"{r['found_lmpath']:.2f} | "
        + ("-" if r["sortie_ref"] is None else f"{r['J_lmpath'] / r['sortie_ref']:.3f}")
        + " | "
        + ("-" if r["sortie_split_ref"] is None else f"{r['J_lmpath'] / r['sortie_split_ref']:.3f}")
        + f" | {r['max_sortie_s']:.0f} |"
    )


#: the P-aware plans of the P rows: (row key, label)
AWARE = (("lmpath", "footprint, anywhere"), ("cell", "one-cell (before)"),
         ("after", "footprint, after"))  # fmt: skip


def _p_line(r: dict[str, Any]) -> str:
    """The P < 1 row: the three P-aware plans and the unaware one under every measure."""
    ks = [k for k, _ in AWARE] + ["unaware"]

    def vals(key: str) -> str:
        return "/".join(f"{r[f'{key}_{k}']:.1f}" for k in ks)

    return (
        f"|   P-rows {r['scene']} N={r['uavs']} bat={'-' if r['battery_s'] is None else 'yes'} "
        f"P={r['p_detect']} | {'/'.join(ks)} | Jfp {vals('Jfp')} | Jcell {vals('Jcell')} | "
        f"sim lit {vals('sim')} | sim cont {vals('simc')} | simg {vals('simg')} | simg/Jfp "
        f"{r['simg_lmpath'] / r['Jfp_lmpath']:.3f} simg/Jcell {r['simg_lmpath'] / r['Jcell_lmpath']:.3f} "
        f"(simg-Jfp)/se {(r['simg_lmpath'] - r['Jfp_lmpath']) / r['simg_se_lmpath']:+.1f} |"
    )


MEASURES = (("sim", "sim literal, real targets"), ("simc", "sim continued, real targets"),
            ("simg", f"sim continued, {PRIOR_TARGETS} prior targets in the ground"),
            ("simp", f"sim continued, {PRIOR_TARGETS} prior targets at photo points"),
            ("Jfp", "J_inf footprint model"), ("Jcell", "J_inf one-cell model"),
            ("Jhfp", "J = E[min(T, own end)] footprint model"))  # fmt: skip


def p_summary(rows: list[dict[str, Any]]) -> list[str]:
    """P < 1: losses > 1 % and wins >= 5 % of each P-aware plan against the unaware one."""
    out: list[str] = []
    for p in sorted(
        {r["p_detect"] for r in rows if r["p_detect"] < 1 and "Jfp_after" in r}, reverse=True
    ):
        rs = [r for r in rows if r["p_detect"] == p and "Jfp_after" in r]
        out += [
            f"P = {p}: {len(rs)} cases (scene x N x battery), one run. Loss = aware / unaware > "
            "1.01, win = <= 0.95; cells: losses, wins (scenes with a win), worst ratio - 1.",
            "| measure | " + " | ".join(lab for _, lab in AWARE) + " |",
            "|---|" + "---|" * len(AWARE),
        ]
        for key, label in MEASURES:
            cells = []
            for k, _ in AWARE:
                ratio = [r[f"{key}_{k}"] / r[f"{key}_unaware"] for r in rs]
                loss = sum(x > 1.01 for x in ratio)
                win = [r["scene"] for r, x in zip(rs, ratio, strict=True) if x <= 0.95]
                cells.append(
                    f"{loss}, {len(win)} ({len(set(win))}), {100 * (max(ratio) - 1):+.1f}%"
                )
            out.append(f"| {label} | " + " | ".join(cells) + " |")
        for k, model, lab in (("lmpath", "Jfp", "footprint"), ("cell", "Jcell", "one-cell")):
            agree = [r[f"simg_{k}"] / r[f"{model}_{k}"] for r in rs]
            z = [(r[f"simg_{k}"] - r[f"{model}_{k}"]) / r[f"simg_se_{k}"] for r in rs]
            out.append(
                f"simg / J_inf, {lab} model on its own plan ({PRIOR_TARGETS} prior targets in "
                f"the ground x {SIMG_SEEDS} detection draws): {min(agree):.3f}-{max(agree):.3f}; "
                f"z = (sim - J) / se {min(z):+.1f} to {max(z):+.1f}, |z| > 3 in "
                f"{sum(abs(x) > 3 for x in z)} of {len(z)}"
            )
        cols = [(key, k) for key in ("sim", "simc") for k, _ in AWARE]
        out.append("| scene | targets | " + " | ".join(
            f"{'sim literal' if key == 'sim' else 'sim continued'} {dict(AWARE)[k]}"
            for key, k in cols) + " | simg / Jfp |")  # fmt: skip
        out.append("|---|---:|" + "---|" * (len(cols) + 1))
        for name in dict.fromkeys(r["scene"] for r in rs):
            cs = [r for r in rs if r["scene"] == name]
            out.append(
                f"| {name} | {cs[0]['targets']} | "
                + " | ".join(
                    ", ".join(_pct(r[f"{key}_{k}"], r[f"{key}_unaware"]) for r in cs)
                    for key, k in cols
                )
                + " | "
                + ", ".join(f"{r['simg_lmpath'] / r['Jfp_lmpath']:.3f}" for r in cs)
                + " |"
            )
    return out


def _pct(a: float, b: float) -> str:
    return f"{100 * (a / b - 1):+.0f}%"


def summary(rows: list[dict[str, Any]]) -> list[str]:
    """The per-scene summary table (markdown lines) of the rows of a run."""
    out = [
        "| scene | m | N·J(N)/J(1), N = 2, 3, 4 | Jinf lmpath / split-cov (P = 1, N = 1..4; no "
        "battery / battery) | sorties, literal J / (J unlimited + swaps), N = 1..4 | sorties, "
        "argued J / J(unlimited routes split), N = 1..4 | P = 0.8 Jinf aware/unaware - 1 "
        "(N = 1, 2; no battery, battery) | P = 0.8 sim literal, aware/unaware - 1 | P = 0.8 sim "
        "continued, aware/unaware - 1 | P = 0.8 sim continued on prior targets, aware/unaware "
        "- 1 | P = 0.8 same, sim / Jinf (aware) |",
        "|---|---:|---|---|---|---|---|---|---|---|---|",
    ]
    for name in dict.fromkeys(r["scene"] for r in rows):
        rs = [r for r in rows if r["scene"] == name]

        def get(n: int, bat: bool, p: float, rs: list[dict[str, Any]] = rs) -> dict[str, Any]:
            return next(r for r in rs if r["uavs"] == n and (r["battery_s"] is not None) == bat
                        and r["p_detect"] == p)  # fmt: skip

        j1 = get(1, False, 1.0)["J_lmpath"]
        scal = ", ".join(f"{n * get(n, False, 1.0)['J_lmpath'] / j1:.2f}" for n in (2, 3, 4))
        vs = " / ".join(
            ", ".join(f"{get(n, b, 1.0)['J_lmpath'] / get(n, b, 1.0)['J_split_cov']:.2f}"
                      for n in (1, 2, 3, 4))
            for b in (False, True)
        )  # fmt: skip
        lit = ", ".join(
            f"{get(n, True, 1.0)['J_lmpath'] / get(n, True, 1.0)['sortie_ref']:.2f}"
            for n in (1, 2, 3, 4)
        )
        arg = ", ".join(
            f"{get(n, True, 1.0)['J_lmpath'] / get(n, True, 1.0)['sortie_split_ref']:.2f}"
            for n in (1, 2, 3, 4)
        )
        cases = [get(n, b, 0.8) for b in (False, True) for n in (1, 2)]
        jinf = ", ".join(_pct(r["J_lmpath"], r["J_unaware"]) for r in cases)
        sl = ", ".join(_pct(r["sim_lmpath"], r["sim_unaware"]) for r in cases)
        sc = ", ".join(_pct(r["simc_lmpath"], r["simc_unaware"]) for r in cases)
        has = [r for r in cases if "simp_lmpath" in r]
        sp = ", ".join(_pct(r["simp_lmpath"], r["simp_unaware"]) for r in has)
        agree = ", ".join(f"{r['simp_lmpath'] / r['J_lmpath']:.2f}" for r in has)
        out.append(
            f"| {name} | {rs[0]['m']} | {scal} | {vs} | {lit} | {arg} | {jinf} | {sl} | {sc} | "
            f"{sp} | {agree} |"
        )
    return out
