#!/usr/bin/env python3
"""The two status tables at the top of docs/reproduction.md, from
docs/reproduction.json (docs/reproduction_json.py), so that the page's lead
carries the current figures without hand-copied numbers:

    python3 docs/status_tables.py

1. Per exp2 rate: the run, its sampled strain, xi and ell with statistical
   and start-systematic errors, ell's relative error with both in
   quadrature, and whether that meets the issue's 15 %.
2. Per exponent: the value with both errors, the combined error against
   the issue's target, the paper's value and the distance from it in
   statistical errors and in all the errors (ours in quadrature with the
   paper's). Beside them, from docs/data/start-significance.json
   (docs/shift_significance.py --json), the start systematic in units of
   its own jackknife error, and the combined error counting the
   systematic only where that exceeds RESOLVED: the issue's definition
   (the largest change of two) counts the noise of the shifted refits as
   a systematic, so the two combined errors bracket what the targets mean.
3. What the targets would take: if every rate's errors fall as
   1/sqrt(strain) (the statistical ones do, "First points"; the
   exponents' start systematics are within their errors the noise of the
   shifted refits, so they would too), an error `e` reaches a target `t`
   at (e / t)^2 times the sampled strain at every rate; the core-hours for
   the strain to add, from each rate's median particle steps per second
   over its runs' run.json files (one thread each).
4. Where a core-hour goes furthest: per exponent and rate, how much one
   more core-hour of strain at that rate alone would cut the exponent's
   statistical error (that rate's errors times sqrt(S / (S + dS)), the
   weighted fit's slope error with the current sqrt(chi^2/dof) scaling
   kept), so that a session with a few core-hours spends them where the
   exponents gain most.
5. The window and grid lengths' exponents (x_min of g_y, r_max of C_rot
   and C_div, from the older protocol's tables), over all the older
   chain's rates and over the exp2 exponents' rates, beside the exp2
   exponent each should follow (r_max^rot ~ xi, r_max^div ~ ell).

docs/refresh_pools.sh runs it after regenerating the JSON, and
crates/jam-py/tests/test_reproduction_json.py checks that the page quotes
its rows.
"""
import json
import math
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from reproduction_json import CHAIN_TOP, EXPONENTS, power_law  # noqa: E402
# The issue's targets: ell's relative error, the exponents' combined errors.
ELL_TARGET = 0.15
TARGETS = {"1/z": 0.02, "1/z'": 0.05, "B/A exponent": 0.08}
# A start systematic counts as resolved above this many of its own
# jackknife errors (the "resolved only" column).
RESOLVED = 2.0
# The paper's errors (its values are in reproduction.json).
PAPER_ERRORS = {"1/z": 0.007, "1/z'": 0.016, "B/A exponent": 0.04}


def decimals(e, two=False):
    """Decimals that show an error to two significant digits if its first
    is 1 (or `two`), else to one."""
    if not e or not math.isfinite(e):
        return 2
    first = e / 10 ** math.floor(math.log10(e))
    return max(0, -math.floor(math.log10(e)) + (1 if two or first < 2 else 0))


def triple(v, e, s, two=False):
    """`v (e) (s)` at the statistical error's decimals."""
    d = decimals(e, two)
    sys = "—" if s is None else f"{s:.{d}f}"
    return f"{v:.{d}f} ({e:.{d}f}) ({sys})"


def rate_rows(rates):
    out = []
    for r in rates:
        if r["model"] != "exp2" or r["ell"] is None:
            continue
        rel = math.hypot(r["ell_error"], r["ell_systematic"] or 0.0) / r["ell"]
        above = " (above the chain: not in the exponents)" if r["rate"] > CHAIN_TOP * (1 + 1e-9) else ""
        out.append(f"| {r['rate']:g} | {r['run']} ({r['strain_sampled']:g}){above} | "
                   f"{triple(r['xi'], r['xi_error'], r['xi_systematic'])} | "
                   f"{triple(r['ell'], r['ell_error'], r['ell_systematic'])} | "
                   f"{100 * rel:.0f} % | {'yes' if rel <= ELL_TARGET else 'no'} |")
    return out


def significance(q, shifts):
    """The start systematic of exponent `q` in units of its own jackknife
    error (from the side that sets it), from start-significance.json's
    `shifts`; the file must hold the same systematic as reproduction.json."""
    s = {x["name"]: x for x in shifts}.get(q["name"])
    if s is None or not math.isclose(s["systematic"], q["systematic"] or 0.0, rel_tol=1e-9):
        raise SystemExit(f"{q['name']}: docs/data/start-significance.json does not hold "
                         "reproduction.json's systematic: rerun docs/shift_significance.py --json")
    side = max((c for c in s["changes"] if c), key=lambda c: abs(c["change"]))
    return abs(side["change"]) / side["error"]


def exponent_rows(quantities, shifts):
    out = []
    for q in quantities:
        if q["name"] not in TARGETS or q["value"] is None:
            continue
        combined = math.hypot(q["error"], q["systematic"] or 0.0)
        sd = significance(q, shifts)
        resolved = combined if sd > RESOLVED else q["error"]
        target = TARGETS[q["name"]]
        paper, pe = q["paper"], PAPER_ERRORS[q["name"]]
        dist_stat = abs(q["value"] - paper) / q["error"]
        dist_all = abs(q["value"] - paper) / math.hypot(combined, pe)
        rates = ", ".join(f"{r:g}" for r in q["rates"])
        out.append(f"| {q['name']} | {rates} | {triple(q['value'], q['error'], q['systematic'], two=True)} | "
                   f"{combined:.4f} | {target} ({'met' if combined <= target else 'not met'}) | "
                   f"{sd:.1f} | {resolved:.4f} ({'met' if resolved <= target else 'not met'}) | "
                   f"{paper} ({pe}) | {dist_stat:.1f} | {dist_all:.1f} |")
    return out


def core_seconds_per_unit(run):
    """One strain unit of `run` (a committed directory under
    docs/data/chain-65536) in core-seconds: steps per unit 1 / (rate dt)
    times N over the median particle steps per second of its runs (the
    median: sessions that shared the cores or were paused run slower;
    runs without timing, still going when pooled, are left out)."""
    d = os.path.join(HERE, "data", "chain-65536", run)
    files = sorted(f for f in os.listdir(d) if f.startswith("run-") and f.endswith(".json")) or ["run.json"]
    # A run still going when it was pooled has no timing yet.
    runs = [r for r in (json.load(open(os.path.join(d, f))) for f in files) if r.get("timing")]
    if not runs:
        raise SystemExit(f"{d}: no run.json with timing")
    # Per core: a run on k threads costs k core-seconds a second.
    median = statistics.median(r["timing"]["particle_steps_per_s"] / r["threads"] for r in runs)
    cfg = runs[0]["config"]
    return cfg["n"] / (cfg["rate"] * cfg["dt"]) / median


def cost_rows(quantities, rates):
    """Per exponent: the strain factor and core-hours that would bring the
    statistical error, and the combined one, to the issue's target."""
    by_rate = {r["rate"]: r for r in rates}
    out = []
    for q in quantities:
        if q["name"] not in TARGETS or q["value"] is None:
            continue
        target = TARGETS[q["name"]]
        runs = [by_rate[x] for x in q["rates"]]
        unit = [core_seconds_per_unit(r["run"]) for r in runs]
        cells = []
        for e in (q["error"], math.hypot(q["error"], q["systematic"] or 0.0)):
            factor = (e / target) ** 2
            if factor <= 1:
                cells += [f"{factor:.2f} (met)", "—"]
                continue
            more = [(factor - 1) * r["strain_sampled"] for r in runs]
            hours = sum(m * u for m, u in zip(more, unit)) / 3600
            # A factor just above 1 would print as 1.00 beside "not met", and
            # its units as zeros: one more digit, and tenths below a unit.
            shown = f"{factor:.2f}" if f"{factor:.2f}" != "1.00" else f"{factor:.3f}"
            units = ", ".join(f"{m:.0f}" if m >= 1 else f"{m:.2g}" for m in more)
            cells += [shown, f"{units}; {hours:.1f}"]
        out.append(f"| {q['name']} | {target} | {' | '.join(cells)} |")
    return out


# Each exponent's length in reproduction.json's rates.
KEYS = {name: key for key, name, _ in EXPONENTS}


def slope_error(rates, key, scale):
    """The slope error of the weighted power-law fit of `key` over `rates`
    (reproduction_json.power_law, from the weights alone), with rate i's
    error multiplied by scale[i]."""
    x = [r["rate"] for r in rates]
    y = [r[key] for r in rates]
    s = [r[key + "_error"] * f for r, f in zip(rates, scale)]
    return power_law(x, y, s)[1]


def leverage_rows(quantities, rates, core_hours=1.0):
    """Per exponent: its statistical error, and per rate the relative cut
    of that error if `core_hours` more of strain went to that rate alone
    (errors there falling as 1/sqrt(strain)), with the strain it buys."""
    by_rate = {r["rate"]: r for r in rates}
    out = []
    for q in quantities:
        if q["name"] not in KEYS or q["value"] is None or len(q["rates"]) < 3:
            continue
        runs = [by_rate[x] for x in q["rates"]]
        key = KEYS[q["name"]]
        # The current error is the weights' error times max(1, sqrt(chi^2/dof)),
        # a factor the scatter sets; it is kept as it is.
        now = slope_error(runs, key, [1.0] * len(runs))
        cells = []
        for i, r in enumerate(runs):
            more = core_hours * 3600 / core_seconds_per_unit(r["run"])
            scale = [1.0] * len(runs)
            scale[i] = math.sqrt(r["strain_sampled"] / (r["strain_sampled"] + more))
            cut = 1 - slope_error(runs, key, scale) / now
            cells.append(f"{-100 * cut:.1f} % ({more:.0f} units)")
        out.append(f"| {q['name']} | {q['error']:.4f} | {' | '.join(cells)} |")
    return out


# Which exp2 exponent each length's exponent is compared with.
BESIDE = {"x_min exponent": None, "r_max rot exponent": "1/z", "r_max div exponent": "1/z'"}


def length_rows(quantities):
    by_name = {q["name"]: q for q in quantities}
    out = []
    for name, other in BESIDE.items():
        q = by_name[name]
        if q["value"] is None:
            continue
        five = q["over_exp2_rates"]
        rates = f"{max(five['rates']):g} .. {min(five['rates']):g}"
        if other is None:
            beside = "—"
        else:
            o = by_name[other]
            beside = (f"{other} = {triple(o['value'], o['error'], o['systematic'], two=True)}: "
                      f"{abs(five['value'] - o['value']) / math.hypot(five['error'], o['error']):.1f} "
                      "statistical errors apart")
        out.append(f"| {name} | {q['value']:.3f} ({q['error']:.3f}), {len(q['rates'])} rates | "
                   f"{five['value']:.3f} ({five['error']:.3f}), {rates} | {beside} | {q['paper']} |")
    return out


def main():
    d = json.load(open(os.path.join(HERE, "reproduction.json")))
    print("| rate | run (sampled strain) | xi (stat) (start sys) | ell (stat) (start sys) | "
          "ell, relative (quadrature) | at 15 % |")
    print("|---|---|---|---|---|---|")
    print("\n".join(rate_rows(d["rates"])))
    print()
    shifts = json.load(open(os.path.join(HERE, "data", "start-significance.json")))["exponents"]
    print("| exponent | rates | here (stat) (start sys) | combined | the issue's target | "
          f"start sys in its own errors | combined, systematic only if > {RESOLVED:g} of them | "
          "paper | from the paper, in statistical errors | in all errors (ours and the paper's) |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    print("\n".join(exponent_rows(d["quantities"], shifts)))
    print()
    print("| exponent | target | strain factor, statistical error | more units per rate "
          "(1e-3 … 5e-5); core-hours | strain factor, combined error | more units per rate; "
          "core-hours |")
    print("|---|---|---|---|---|---|")
    print("\n".join(cost_rows(d["quantities"], d["rates"])))
    print()
    rates = next(q["rates"] for q in d["quantities"] if q["name"] == "1/z")
    print("| exponent | statistical error | one core-hour more at "
          + " | at ".join(f"{r:g}" for r in rates) + " |")
    print("|---|---|" + "---|" * len(rates))
    print("\n".join(leverage_rows(d["quantities"], d["rates"])))
    print()
    print("| length exponent (older protocol) | over the older chain | over the exp2 exponents' "
          "rates | beside the exp2 exponent | paper |")
    print("|---|---|---|---|---|")
    print("\n".join(length_rows(d["quantities"])))


if __name__ == "__main__":
    main()
