"""Rows of the accuracy tables: one group of jobs (the seeds of one setting) reduced to numbers."""
import math, statistics

from jobs import jammed_fraction, ok, pooled_error, seed_mean


def reduce(results, strain_measure=None):
    """Seed mean of S and P with both error bars (seed scatter; pooled blocking error), the pooled
    jammed fraction (QS), and the cost per job. `err` is the larger of the two S errors."""
    r = ok(results)
    if not r:
        failed = [x for x in results if x is not None and "failed" in x]
        return {"n": 0, "failed": failed[0]["failed"] if failed else None}
    S, S_seed = seed_mean([x["S"] for x in r])
    P, P_seed = seed_mean([x["P"] for x in r])
    S_block = pooled_error([x["S_err"] for x in r])
    row = {"n": len(r), "S": S, "S_seed": S_seed, "S_block": S_block, "P": P, "P_seed": P_seed,
           "err": max(S_block, S_seed) if not math.isnan(S_seed) else S_block,
           "wall": statistics.mean(x["wall_seconds"] for x in r),
           "cpu": statistics.mean(x.get("cpu_seconds", float("nan")) for x in r),
           "steps": statistics.mean(x["steps"] for x in r),
           "strain": statistics.mean(x.get("strain_measured", strain_measure or float("nan")) for x in r)}
    if "relax_steps_mean" in r[0]:
        p, lo, hi, n_eff = jammed_fraction(r)
        row.update(jf=p, jf_lo=lo, jf_hi=hi, jf_neff=n_eff,
                   relax=statistics.mean(x["relax_steps_mean"] for x in r),
                   relax_max=max(x["relax_steps_max"] for x in r),
                   residual=max(x["residual_force_max"] for x in r),
                   z=statistics.mean(x["z"] for x in r))
    return row


# Relaxed unjammed states carry stresses at round-off of the force balance (|S| ~ 1e-11 at N = 256
# with f_tol = 1e-9); below this two values of S are both zero for the comparison.
ZERO_STRESS = 1e-8


def fmt(v, spec=".3e"):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else format(v, spec)


def within(row, ref, k=2.0):
    """Whether S of row agrees with ref within k combined standard errors ('yes'/'NO')."""
    if not row.get("n") or not ref.get("n"):
        return "-"
    if max(abs(row["S"]) + k * row["err"], abs(ref["S"]) + k * ref["err"]) < ZERO_STRESS:
        return "yes (both 0)"
    d = abs(row["S"] - ref["S"])
    e = math.hypot(row["err"], ref["err"])
    return "yes" if d <= k * e else "NO"


def within_jf(row, ref, k=2.0):
    """Same for the jammed fraction, with the half-widths of the 1-sigma Wilson intervals as sigma."""
    if not row.get("n") or not ref.get("n") or "jf" not in row:
        return "-"
    e = math.hypot((row["jf_hi"] - row["jf_lo"]) / 2, (ref["jf_hi"] - ref["jf_lo"]) / 2)
    return "yes" if abs(row["jf"] - ref["jf"]) <= k * e else "NO"
