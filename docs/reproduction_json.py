#!/usr/bin/env python3
"""docs/reproduction.json from the committed tables of the N = 65536 chain
(docs/data/chain-65536/rate-*/: run.json for N and the sampled strain,
blocks files for pooled runs (docs/pool_runs.sh), interim.json for a run
still going, fit-current.json for the fit by the
current protocol, docs/analysis.md "The fit range and its systematic
error"; per rate the run with the most sampled strain):

    python3 docs/reproduction_json.py > docs/reproduction.json

Per rate: the model, xi, ell, B/A with jackknife (statistical) and start
(systematic) errors. Per quantity: the power-law exponent against the
rate, fitted by weighted least squares in logs over the rates of the
chain (1e-3 and below: CHAIN_TOP) where the quantity is determined (exp2 for xi, ell and B/A: the paper's 1/z is from
exp2's xi), its error from the weights (times sqrt(chi^2/dof) where that
exceeds 1), the local slopes between neighbouring rates beside it, and the
start systematic as the
largest change of the exponent when every rate's fit start moves to its
+50 % (or -50 %) shift together, as `jam sweep` does (where a rate has
no fit from one shift's start, its other shift's value stands in, and the
quantity's note says so).

Per rate also C_rot/C_div at large r (the mean over the annuli at
r >= 0.6 L/2, docs/reproduction.py's measure) of the most sampled run with
a windows.csv, with the jackknife error over its blocks where it is a
pool, and as its systematic the change when the first block (the
strain right after a rate change) is left out.

The quantities this chain does not measure come from the older
sections of reproduction.md, by their scripts' own functions on their
committed tables: the x_min and r_max exponents and beta/nu from
docs/reproduction-65536.csv (docs/reproduction.py: equal weights, errors
from the scatter; beta/nu over the rates with xi > 6), beta and nu from
docs/collapse-16384.csv (docs/collapse.py: the points in the paper's
window phi_J - phi_eff <= 0.005), each with its N, rates and protocol in
its note. Quantities not measured at all are null. The standard library
and the jam package (jam.power_law, jam.jackknife_tables; pip install
./crates/jam-py, docs/python.md).
"""
import glob
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from sweep_runs import jam_package  # noqa: E402
from sweep_runs import power_law as local_power_law  # noqa: E402
from sweep_runs import box_length, read_table  # noqa: E402
from reproduction import beta_over_nu, far_ratio  # noqa: E402
from reproduction import rows as table_rows  # noqa: E402
import block_trend  # noqa: E402
from pool_growth import frame_strain, is_pool, read_pool  # noqa: E402
import collapse  # noqa: E402
# The paper's values, for the reader (name as the paper writes it; the
# values reproduction.md quotes beside ours).
PAPER = {
    "1/z": 0.270, "1/z'": 0.415, "B/A exponent": 0.16, "nu": 1.0, "nu'": None,
    "omega": None, "x_min exponent": 0.2, "r_max rot exponent": 0.25,
    "r_max div exponent": 0.39, "C_rot/C_div": 3.5, "beta/nu": 2.68, "beta": 2.62,
}


def sampled_strain(d):
    """The strain a committed run directory sampled: pooled blocks
    (docs/pool_runs.sh's blocks files) sampled their frames; a run still
    going (interim.json) only part of its strain."""
    interim = os.path.join(d, "interim.json")
    if is_pool(d):
        b = read_pool(d)
        frames = sum(x["frames"] for x in b["line_blocks"])
        return round(frames * frame_strain(b["state_point"]), 6)
    if os.path.exists(interim):
        return json.load(open(interim))["strain_sampled"]
    c = json.load(open(os.path.join(d, "run.json")))["config"]
    return round(c["strain"] - c["transient"], 12)


def rows():
    out = []
    for d in glob.glob(os.path.join(HERE, "data", "chain-65536", "rate-*")):
        run = json.load(open(os.path.join(d, "run.json")))
        fit = json.load(open(os.path.join(d, "fit-current.json")))
        c = run["config"]
        sampled = sampled_strain(d)
        out.append({
            "rate": c["rate"],
            "n": c["n"],
            "run": os.path.basename(d),
            "strain_sampled": sampled,
            "model": fit.get("model"),
            "xi": fit.get("xi"),
            "xi_error": fit.get("xi_error"),
            "xi_systematic": fit.get("xi_systematic"),
            "ell": fit.get("ell"),
            "ell_error": fit.get("ell_error"),
            "ell_systematic": fit.get("ell_systematic"),
            "b_over_a": fit.get("B_over_A"),
            "b_over_a_error": fit.get("B_over_A_error"),
            "b_over_a_systematic": fit.get("B_over_A_systematic"),
            "_shifted": {
                "xi": fit.get("xi_shifted") or [],
                "ell": fit.get("ell_shifted") or [],
                "b_over_a": fit.get("B_over_A_shifted") or [],
            },
        })
    # One run per rate and N: the one with the most sampled strain (the long
    # run at 1e-4 continues the short one's steady state).
    best = {}
    for r in out:
        k = (r["rate"], r["n"])
        if k not in best or r["strain_sampled"] > best[k]["strain_sampled"]:
            best[k] = r
    return sorted(best.values(), key=lambda r: -r["rate"])


# The exponents are fitted over the chain, 1e-3 and below. A rate
# above it (2e-3, run to see whether a fourth rate gives ell at 15 %) is
# reported per rate but stays out of the power laws, which would otherwise
# reach further from the paper's rates (1e-4 and below at this N).
CHAIN_TOP = 1e-3


def chain_rows(rs):
    """The rows the exponents are fitted over: rates at or below CHAIN_TOP."""
    return [r for r in rs if r["rate"] <= CHAIN_TOP * (1 + 1e-9)]


def power_law(x, y, s):
    """Weighted least squares of ln y = ln c + a ln x with sigma(ln y) = s/y
    (jam.power_law, the fit of `jam fit --model power` and `jam sweep`): the
    slope a, its error from the weights, and chi^2/dof."""
    r = jam_package().power_law(x, y, s)
    return r["params"]["a"], r["stderr"]["a"], r["chi2_per_dof"]


def exponent(rs, key, name, sign):
    """The exponent of `key` against the rate over the exp2 rates."""
    pts = [r for r in rs if r["model"] == "exp2" and r[key] and r[key + "_error"]]
    base = {"name": name, "value": None, "error": None, "systematic": None,
            "n": sorted({r["n"] for r in pts}) or None,
            "rates": [r["rate"] for r in pts], "paper": PAPER[name]}
    if len(pts) < 2:
        base["note"] = f"{len(pts)} rates with exp2 {key}: no exponent"
        return base
    x = [r["rate"] for r in pts]
    if len(pts) == 2:
        # The local slope between two rates: an effective exponent with a
        # first-order error, not a fit over a range (no chi^2).
        fit = lambda x, y, s: local_power_law(x, y, s)[:3]  # noqa: E731
        base["note"] = "local slope between two rates (no fit over a range)"
    else:
        fit = power_law
    a, err, chi2 = fit(x, [r[key] for r in pts], [r[key + "_error"] for r in pts])
    if chi2 is not None and chi2 > 1:
        # A scatter about the line larger than the errors (the curvature of a
        # crossover): the error grows by sqrt(chi^2/dof), as in sweep_runs.
        err *= chi2 ** 0.5
        base["note"] = f"error scaled by sqrt(chi^2/dof) = {chi2 ** 0.5:.2f}"
    if len(pts) > 2:
        # The local slopes between neighbouring rates beside the fit, to show
        # a bend (statistical errors only, first order).
        base["local_slopes"] = []
        for p, q in zip(pts, pts[1:]):
            a_pq, e_pq = local_power_law([p["rate"], q["rate"]], [p[key], q[key]],
                                         [p[key + "_error"], q[key + "_error"]])[:2]
            base["local_slopes"].append({"rates": [p["rate"], q["rate"]],
                                         "value": sign * a_pq, "error": e_pq})
    sys, stand_ins = [], set()
    for side in (0, 1):
        ys = []
        for r in pts:
            shifted = (r["_shifted"][key] + [None, None])[:2]
            v = shifted[side]
            if v is None and shifted[1 - side] is not None:
                # No fit from this side's start at this rate: its other
                # shift stands in (a rate's own systematic is the larger
                # change of the two, so this keeps every rate's share).
                v = shifted[1 - side]
                stand_ins.add(r["rate"])
            ys.append(v)
        if all(v is not None and v > 0 for v in ys):
            a_side, _, _ = fit(x, ys, [r[key + "_error"] for r in pts])
            sys.append(abs(a_side - a))
    if sys and stand_ins:
        base["note"] = (base.get("note", "") + "; " if "note" in base else "") + \
            "systematic: at rates " + ", ".join(f"{q:g}" for q in sorted(stand_ins, reverse=True)) + \
            " one start shift had no fit and the other stood in"
    base.update({
        "value": sign * a, "error": err,
        "systematic": max(sys) if sys else None, "chi2_per_dof": chi2,
    })
    if not sys:
        base["note"] = (base.get("note", "") + "; " if "note" in base else "") + \
            "no start shift gives a value at every rate"
    return base


def far_ratios():
    """Per rate, C_rot/C_div at large r of the most sampled run that has a
    windows.csv: (value, jackknife error, first-block shift, run), the
    last two None where it is not a pool of blocks."""
    best = {}
    for d in glob.glob(os.path.join(HERE, "data", "chain-65536", "rate-*")):
        if not os.path.exists(os.path.join(d, "windows.csv")):
            continue
        rate = json.load(open(os.path.join(d, "run.json")))["config"]["rate"]
        strain = sampled_strain(d)
        if rate not in best or strain > best[rate][0]:
            best[rate] = (strain, d)
    out = {}
    for rate, (_, d) in best.items():
        if is_pool(d):
            _, value, loo = block_trend.measures(d)
            out[rate] = (value, jam_package().jackknife_error(loo), abs(loo[0] - value),
                         os.path.basename(d))
        else:
            length = box_length(json.load(open(os.path.join(d, "run.json")))["config"])
            out[rate] = (far_ratio(table_rows(os.path.join(d, "windows.csv")), length),
                         None, None, os.path.basename(d))
    return out


def old_quantity(name, fit, sign, n, rates, note):
    """A quantity of reproduction.md's older sections from
    sweep_runs.power_law's (a, error, chi^2/dof, points)."""
    a, err, chi2, _ = fit
    return {"name": name, "value": None if a is None else sign * a, "error": err,
            "systematic": None, "n": [n], "rates": rates, "paper": PAPER[name],
            "chi2_per_dof": chi2, "note": note}


def older_sections(z_rates):
    """The x_min and r_max exponents, beta/nu, beta and nu from the older
    sections' committed tables (reproduction-65536.csv, collapse-16384.csv);
    the exponents also over `z_rates`, the rates of the exp2 1/z."""
    chain = sorted((r for r in read_table(os.path.join(HERE, "reproduction-65536.csv"))
                    if r["phi"] == 0.8433), key=lambda r: -r["rate"])
    rates = [r["rate"] for r in chain]
    old = ("the older protocol (N = 65536, 5 strain units a rate, frames every 0.1; "
           "reproduction.md, 'N = 65536, gammadot 1e-3 -> 5e-6')")
    out = []
    for key, name, what in [("x_min_gy", "x_min exponent", "x_min of g_y (grid step 0.5)"),
                            ("r_max_rot", "r_max rot exponent", "r_max of C_rot (annuli dr = 1)"),
                            ("r_max_div", "r_max div exponent", "r_max of C_div (annuli dr = 1)")]:
        ys = [r[key] for r in chain]
        five = [(x, y) for x, y in zip(rates, ys) if min(z_rates) <= x <= max(z_rates)]
        a5 = local_power_law([x for x, _ in five], [y for _, y in five])
        q = old_quantity(
            name, local_power_law(rates, ys), -1.0, 65536, rates,
            f"{what} against the rate, equal weights, error from the scatter, from {old}; "
            f"over the rates of 1/z here ({max(z_rates):g} .. {min(z_rates):g}) "
            f"{-a5[0]:.3f} +- {a5[1]:.3f}")
        # The same exponent over the exp2 exponents' rates, so that the page
        # compares it with 1/z and 1/z' over one range (status_tables.py).
        q["over_exp2_rates"] = {"value": -a5[0], "error": a5[1],
                                "rates": [x for x, _ in five]}
        out.append(q)
    big = [r["rate"] for r in chain if r["xi"] > 6]
    table = read_table(os.path.join(HERE, "collapse-16384.csv"))
    above = sorted((r for r in table if r["phi"] == 0.85), key=lambda r: -r["rate"])
    slopes = ", ".join(
        f"{local_power_law([a['xi'], b['xi']], [a['p_over_rate'], b['p_over_rate']])[0]:.2f} "
        f"({a['rate']:g} -> {b['rate']:g})"
        for a, b in zip(above, above[1:]) if max(a["xi"], b["xi"]) > 6)
    out.append(old_quantity(
        "beta/nu", beta_over_nu(chain), 1.0, 65536, big,
        f"slope of p/gammadot against the exp1 xi over the rates with xi > 6 (two points, "
        f"errors of both), from {old}; along phi = 0.85 (N = 16384, collapse-16384.csv) "
        f"the local slopes with xi > 6 at one end are {slopes} (the last where the box "
        "cuts xi off)"))
    eff = [r for r in table if r["dphi_eff"] <= collapse.WINDOW]
    where = (f"the points with phi_J - phi_eff <= {collapse.WINDOW} (phi = 0.85, "
             "N = 16384, exp1 xi; reproduction.md, 'phi = 0.83 and 0.85'), where xi is cut "
             "off by the box")
    for key, name in [("p_over_rate", "beta"), ("xi", "nu")]:
        out.append(old_quantity(name, collapse.law(eff, key), -1.0, 16384,
                                [r["rate"] for r in eff],
                                f"power law against phi_J - phi_eff over {where}"))
    return out


# The exp2 exponents: the length (a key of the rate rows), the paper's
# name, and the sign that makes the paper's exponent of the power law.
EXPONENTS = [("xi", "1/z", -1.0), ("ell", "1/z'", -1.0), ("b_over_a", "B/A exponent", 1.0)]


def main():
    rs = rows()
    chain = chain_rows(rs)
    quantities = []
    for key, name, sign in EXPONENTS:
        q = exponent(chain, key, name, sign)
        above = [r for r in rs if r not in chain and r["model"] == "exp2"]
        if above and q["value"] is not None:
            # What the rates above the chain would do to the fit (the reason
            # they stay out: the power law bends there).
            w = exponent(rs, key, name, sign)
            rates = ", ".join(f"{r['rate']:g}" for r in above)
            first = w["local_slopes"][0]
            q["note"] = (q["note"] + "; " if "note" in q else "") + (
                f"with {rates} (above the chain) it would be {w['value']:.3f} "
                f"({w['error']:.3f}), chi^2/dof {w['chi2_per_dof']:.2f}, the local slope "
                f"to {first['rates'][1]:g} {first['value']:.2f} ({first['error']:.2f})")
        quantities.append(q)
    ratios = far_ratios()
    for r in rs:
        del r["_shifted"]
        v, e, first, run = ratios.get(r["rate"], (None, None, None, None))
        r.update({"c_rot_over_c_div": v, "c_rot_over_c_div_error": e,
                  "c_rot_over_c_div_systematic": first, "windows_run": run})
    low = min((x for x in rs if x["c_rot_over_c_div_error"]), key=lambda x: x["rate"])
    older_chain = ", ".join(
        f"{r['rot_over_div_far']:.2f} at {r['rate']:g}"
        for r in sorted(read_table(os.path.join(HERE, "reproduction-65536.csv")),
                        key=lambda r: -r["rate"])
        if r["phi"] == 0.8433 and r["rate"] < low["rate"])
    quantities.append({
        "name": "C_rot/C_div", "value": low["c_rot_over_c_div"],
        "error": low["c_rot_over_c_div_error"],
        "systematic": low["c_rot_over_c_div_systematic"], "n": [low["n"]],
        "rates": [low["rate"]], "paper": PAPER["C_rot/C_div"],
        "note": (f"at large r (r >= 0.6 L/2) at the lowest rate with jackknife blocks, "
                 f"{low['rate']:g} ({low['windows_run']}); systematic: the change with the "
                 "first block (right after the rate change) left out; it still rises as the "
                 f"rate falls (per rate in 'rates'); below it the older protocol gives "
                 f"{older_chain}, without errors (reproduction-65536.csv)")})
    older = {q["name"]: q for q in older_sections(quantities[0]["rates"])}
    for name in ["nu", "nu'", "omega", "x_min exponent", "r_max rot exponent",
                 "r_max div exponent", "beta/nu", "beta"]:
        quantities.append(older.get(name) or {
            "name": name, "value": None, "error": None, "systematic": None, "n": None,
            "rates": [], "paper": PAPER[name],
            "note": "not measured: the paper's corrections to scaling need a collapse fit "
                    "with a correction term over several phi, which jam has not done"})
    print(json.dumps({
        "source": "docs/data/chain-65536 (python3 docs/reproduction_json.py)",
        "quantities": quantities,
        "rates": rs,
    }, indent=1))


if __name__ == "__main__":
    main()
