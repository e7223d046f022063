#!/usr/bin/env python3
"""docs/reproduction.json from the committed tables of the N = 65536 chain
(docs/data/chain-65536/rate-*/: run.json for N and the sampled strain,
blocks.json for pooled runs (docs/pool_runs.sh), interim.json for a run
still going, fit-current.json for the fit by the
current protocol, docs/analysis.md "The fit range and its systematic
error"; per rate the run with the most sampled strain):

    python3 docs/reproduction_json.py > docs/reproduction.json

Per rate: the model, xi, ell, B/A with jackknife (statistical) and start
(systematic) errors. Per quantity: the power-law exponent against the
rate, fitted by weighted least squares in logs over the rates where the
quantity is determined (exp2 for xi, ell and B/A: the paper's 1/z is from
exp2's xi), its error from the weights (times sqrt(chi^2/dof) where that
exceeds 1), the local slopes between neighbouring rates beside it, and the
start systematic as the
largest change of the exponent when every rate's fit start moves to its
+50 % (or -50 %) shift together, as `jam sweep` does (where a rate has
no fit from one shift's start, its other shift's value stands in, and the
quantity's note says so). Quantities not
measured here are null. The standard library and the jam package
(jam.power_law; pip install ./crates/jam-py, docs/python.md).
"""
import glob
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from sweep_runs import jam_package  # noqa: E402
from sweep_runs import power_law as local_power_law  # noqa: E402
# The paper's values, for the reader (name as the paper writes it).
PAPER = {
    "1/z": 0.270, "1/z'": 0.415, "B/A exponent": 0.16, "nu": 1.0, "nu'": None,
    "omega": None, "x_min exponent": None, "r_max rot exponent": None,
    "r_max div exponent": None, "C_rot/C_div": None, "beta/nu": None, "beta": None,
}


def rows():
    out = []
    for d in glob.glob(os.path.join(HERE, "data", "chain-65536", "rate-*")):
        run = json.load(open(os.path.join(d, "run.json")))
        fit = json.load(open(os.path.join(d, "fit-current.json")))
        c = run["config"]
        # Pooled blocks (blocks.json, docs/pool_runs.sh) sampled their frames;
        # a run still going (interim.json) only part of its strain.
        blocks = os.path.join(d, "blocks.json")
        interim = os.path.join(d, "interim.json")
        if os.path.exists(blocks):
            b = json.load(open(blocks))
            frames = sum(x["frames"] for x in b["line_blocks"])
            sampled = round(frames * b["state_point"]["corr_every"], 6)
        elif os.path.exists(interim):
            sampled = json.load(open(interim))["strain_sampled"]
        else:
            sampled = round(c["strain"] - c["transient"], 12)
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


def main():
    rs = rows()
    quantities = [
        exponent(rs, "xi", "1/z", -1.0),
        exponent(rs, "ell", "1/z'", -1.0),
        exponent(rs, "b_over_a", "B/A exponent", 1.0),
    ]
    for name in ["nu", "nu'", "omega", "x_min exponent", "r_max rot exponent",
                 "r_max div exponent", "C_rot/C_div", "beta/nu", "beta"]:
        quantities.append({"name": name, "value": None, "error": None, "systematic": None,
                           "n": None, "rates": [], "paper": PAPER[name],
                           "note": "not measured in the N = 65536 chain"})
    for r in rs:
        del r["_shifted"]
    print(json.dumps({
        "source": "docs/data/chain-65536 (python3 docs/reproduction_json.py)",
        "quantities": quantities,
        "rates": rs,
    }, indent=1))


if __name__ == "__main__":
    main()
