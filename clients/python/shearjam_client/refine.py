"""Adaptive refinement of a campaign (`shearjam-campaign refine CAMPAIGN --budget CORE_HOURS`).

Pure planning: from the campaign's state points, its job records and its current phi_J, propose
new jobs where they sharpen the estimate of phi_J, estimate what each costs from the throughput
the done jobs measured, and keep the most useful ones that fit the budget. Nothing here talks to
the server (refine_campaign in cli.py does), so the plan is tested on plain data.

Proposals, in order of use (tier), each a state point run with the seeds of its neighbours:
  0 "crossing": QS, per protocol and N, the phi midway between neighbouring points whose jammed
    fraction lies on either side of 1/2;
  1 "phi_J": the phi midway in the interval holding phi_J and its two neighbour intervals, for
    every QS (protocol, N) and every frictionless SLLOD (protocol, rate);
  2 "lower rate": SLLOD at the next lower rate (the lowest rate times the ratio of the two lowest,
    or / 3 with one rate) at the existing phi values nearest phi_J.
Within a tier the cheaper point goes first; points are taken greedily while the budget lasts (one
that does not fit is skipped, a cheaper later one may still fit). Intervals narrower than
2 * min_dphi are not split again.

Cost: core-seconds = particle-steps / throughput. A SLLOD job takes (strain_transient +
strain_measure) / (gamma_dot dt) MD steps; a QS job takes the MD steps per unit strain that the
same protocol measured at that N (the larger of its two phi neighbours: relaxations get longer
near jamming), or the protocol's median over all N. Throughput is the median over done jobs of
the same method of summary.steps * N / (summary.wall_seconds * threads) (threads from
result.provenance, 1 when absent), falling back on the other method's, then on
ASSUMED_THROUGHPUT, with the basis reported in the plan.
"""
import bisect
import json
import statistics
from dataclasses import dataclass, field

# Particle-steps per core-second when no done job measured one (the order of this engine at
# N ~ 10^3 on one core of the 2-core VM; only used to rank, and reported as "assumed").
ASSUMED_THROUGHPUT = 5e6

_STATE = ("phi", "gamma_dot", "mu", "N", "seed", "campaign")
TIERS = {0: "crossing", 1: "phi_J", 2: "lower rate"}


@dataclass
class Candidate:
    tier: int
    method: str
    phi: float
    N: int
    gamma_dot: float
    specs: list
    core_hours: float
    basis: str
    why: str
    chosen: bool = False

    @property
    def reason(self):
        return TIERS[self.tier]

    def describe(self):
        rate = "" if self.method == "qs" else f" gamma_dot={self.gamma_dot:g}"
        mark = "+" if self.chosen else "-"
        return (f"{mark} {self.reason:<10} {self.method:<5} N={self.N:<6} phi={self.phi:<9.6g}{rate}"
                f"  {len(self.specs)} jobs  {self.core_hours:.3g} core-h ({self.basis})  {self.why}")


@dataclass
class Plan:
    campaign: str
    budget: float
    phi_J: float
    phi_J_from: str
    candidates: list = field(default_factory=list)
    notes: list = field(default_factory=list)

    @property
    def chosen(self):
        return [c for c in self.candidates if c.chosen]

    @property
    def specs(self):
        return [s for c in self.chosen for s in c.specs]

    @property
    def core_hours(self):
        return sum(c.core_hours for c in self.chosen)


def protocol_key(spec):
    """What makes two jobs comparable: the resolved spec minus state point, seed and label."""
    return json.dumps({k: v for k, v in spec.items() if k not in _STATE}, sort_keys=True)


def spec_key(spec):
    return json.dumps({k: (_round(v) if isinstance(v, float) else v) for k, v in spec.items() if k != "campaign"},
                      sort_keys=True)


def _round(x, digits=10):
    return float(f"{x:.{digits}g}")


class CostModel:
    def __init__(self, done_jobs):
        self.throughput = {}
        self.steps_per_strain = {}  # (protocol key, N) -> [(phi, steps per strain)]
        by_method = {}
        for job in done_jobs:
            spec, res = job.get("spec") or {}, job.get("result") or {}
            steps, wall = res.get("steps"), res.get("wall_seconds")
            if not isinstance(steps, (int, float)) or steps <= 0:
                continue
            method = spec.get("method", "sllod")
            threads = (res.get("provenance") or {}).get("threads") or 1
            if isinstance(wall, (int, float)) and wall > 0:
                by_method.setdefault(method, []).append(steps * spec["N"] / (wall * threads))
            if method == "qs":
                strain = spec.get("strain_transient", 0) + spec.get("strain_measure", 0)
                if strain > 0:
                    self.steps_per_strain.setdefault((protocol_key(spec), spec["N"]), []).append(
                        (spec["phi"], steps / strain))
        for m, vals in by_method.items():
            self.throughput[m] = statistics.median(vals)
        for v in self.steps_per_strain.values():
            v.sort()

    def rate(self, method):
        if method in self.throughput:
            return self.throughput[method], "measured"
        if self.throughput:
            return statistics.median(self.throughput.values()), "measured on the other method"
        return ASSUMED_THROUGHPUT, "assumed throughput"

    def md_steps(self, spec):
        strain = spec["strain_transient"] + spec["strain_measure"]
        if spec.get("method") != "qs":
            return strain / (spec["gamma_dot"] * spec["dt"])
        key = protocol_key(spec)
        rows = self.steps_per_strain.get((key, spec["N"]))
        if rows:
            phis = [p for p, _ in rows]
            i = bisect.bisect_left(phis, spec["phi"])
            near = rows[max(0, i - 1):i + 1]
            return strain * max(s for _, s in near)
        same = [s for (k, _), rows in self.steps_per_strain.items() if k == key for _, s in rows]
        if same:
            return strain * statistics.median(same)
        return strain / spec["qs"]["dgamma"] * 1000.0  # no QS job measured: 1000 MD steps per QS step

    def core_hours(self, spec):
        rate, basis = self.rate(spec.get("method", "sllod"))
        return spec["N"] * self.md_steps(spec) / rate / 3600.0, basis


def estimate_phi_j(qs_points):
    """phi_J when no fit gives one: where the jammed fraction of the largest N crosses 1/2
    (linear interpolation between the bracketing points), or None."""
    if not qs_points:
        return None
    n_max = max(p["N"] for p in qs_points)
    rows = sorted((p["phi"], p["jammed_fraction"]) for p in qs_points
                  if p["N"] == n_max and p.get("jammed_fraction") is not None)
    for (a, fa), (b, fb) in zip(rows, rows[1:]):
        if fa < 0.5 <= fb:
            return a + (0.5 - fa) * (b - a) / (fb - fa)
    return None


def phi_j_from_fits(fits_reply):
    """phi_J of the newest converged jammed_fraction fit among the campaign's latest fits."""
    for rec in fits_reply.get("fits", []):
        if rec.get("kind") == "jammed_fraction" and rec.get("status") == "ok":
            v = ((rec.get("result") or {}).get("params") or {}).get("phi_J", {}).get("value")
            if isinstance(v, (int, float)):
                return float(v), f"fit #{rec.get('id')}"
    return None, None


def plan(campaign, budget, points, jobs, phi_J=None, phi_J_from="given", min_dphi=1e-4, lower_rate_points=3,
         rate_factor=None):
    """The refinement plan. points: GET /api/points rows of the campaign (any method); jobs: its
    job records (all statuses: existing specs are never proposed again); phi_J: the current
    estimate (None: from the QS crossing of the largest N)."""
    if not (isinstance(budget, (int, float)) and budget > 0):
        raise ValueError("budget must be a positive number of core-hours")
    by_id = {j["id"]: j for j in jobs}
    done = [j for j in jobs if j.get("status") == "done"]
    model = CostModel(done)
    qs = [p for p in points if p.get("method") == "qs" and p.get("mu", 0) == 0]
    sl = [p for p in points if p.get("method") == "sllod" and p.get("mu", 0) == 0]
    if phi_J is None:
        phi_J = estimate_phi_j(qs)
        phi_J_from = "QS crossing of the largest N" if phi_J is not None else "none"
    out = Plan(campaign, budget, phi_J, phi_J_from)
    existing = {spec_key(j["spec"]) for j in jobs if j.get("spec")}
    proposed = set()

    def propose(tier, template_point, phi, gamma_dot, seeds, why):
        template = _template(template_point, by_id)
        if template is None:
            return
        specs = []
        for seed in seeds:
            s = dict(template)
            s.update(phi=_round(phi), seed=seed, campaign=campaign)
            if s.get("method") != "qs":
                s["gamma_dot"] = _round(gamma_dot, 3)
            k = spec_key(s)
            if k in existing or k in proposed:
                continue
            proposed.add(k)
            specs.append(s)
        if not specs:
            return
        cost = 0.0
        basis = ""
        for s in specs:
            h, basis = model.core_hours(s)
            cost += h
        out.candidates.append(Candidate(tier, specs[0].get("method", "sllod"), specs[0]["phi"], specs[0]["N"],
                                        specs[0]["gamma_dot"], specs, cost, basis, why))

    for (_, n), rows in _curves(qs, lambda p: (p["protocol"], p["N"])).items():
        rows = [p for p in rows if p.get("jammed_fraction") is not None]
        for a, b in zip(rows, rows[1:]):
            fa, fb = a["jammed_fraction"], b["jammed_fraction"]
            if min(fa, fb) < 0.5 <= max(fa, fb):
                if b["phi"] - a["phi"] >= 2 * min_dphi:
                    propose(0, a, (a["phi"] + b["phi"]) / 2, 0.0, _seeds(a, b),
                            f"f = {fa:.2f} at {a['phi']:g}, {fb:.2f} at {b['phi']:g}")
        if phi_J is not None:
            for a, b in _around(rows, phi_J):
                if b["phi"] - a["phi"] >= 2 * min_dphi:
                    propose(1, a, (a["phi"] + b["phi"]) / 2, 0.0, _seeds(a, b),
                            f"interval [{a['phi']:g}, {b['phi']:g}] near phi_J")
    if phi_J is None:
        if sl:
            out.notes.append("no phi_J (no jammed_fraction fit, no QS crossing): SLLOD points not refined")
    else:
        for key, rows in _curves(sl, lambda p: (p["protocol"], p["N"], p["gamma_dot"])).items():
            for a, b in _around(rows, phi_J):
                if b["phi"] - a["phi"] >= 2 * min_dphi:
                    propose(1, a, (a["phi"] + b["phi"]) / 2, key[2], _seeds(a, b),
                            f"interval [{a['phi']:g}, {b['phi']:g}] near phi_J")
        for (_, n), rows in _curves(sl, lambda p: (p["protocol"], p["N"])).items():
            rates = sorted({p["gamma_dot"] for p in rows})
            factor = rate_factor or (rates[1] / rates[0] if len(rates) > 1 else 3.0)
            new_rate = rates[0] / factor
            lowest = [p for p in rows if p["gamma_dot"] == rates[0]]
            for p in sorted(lowest, key=lambda p: (abs(p["phi"] - phi_J), p["phi"]))[:lower_rate_points]:
                propose(2, p, p["phi"], new_rate, p.get("seed_values") or [1],
                        f"rate {rates[0]:g} / {factor:.3g} at phi = {p['phi']:g}")
    out.candidates.sort(key=lambda c: (c.tier, c.core_hours, c.method, c.N, c.phi, c.gamma_dot))
    left = budget
    for c in out.candidates:
        if c.core_hours <= left:
            c.chosen = True
            left -= c.core_hours
    if not out.candidates:
        out.notes.append("nothing to refine: no crossing, and no interval around phi_J wider than 2 * min_dphi")
    return out


def _curves(points, key):
    groups = {}
    for p in points:
        groups.setdefault(key(p), []).append(p)
    return {k: sorted(v, key=lambda p: p["phi"]) for k, v in groups.items()}


def _around(rows, phi_J):
    """The interval of `rows` (sorted by phi) holding phi_J and its neighbour on each side."""
    phis = [p["phi"] for p in rows]
    i = bisect.bisect_right(phis, phi_J)  # rows[i-1].phi <= phi_J < rows[i].phi
    if i == 0 or i == len(rows):
        return []
    return [(rows[k], rows[k + 1]) for k in (i - 2, i - 1, i) if 0 <= k and k + 1 < len(rows)]


def _seeds(a, b):
    return sorted(set(a.get("seed_values") or [1]) | set(b.get("seed_values") or [1]))


def _template(point, by_id):
    for job_id in point.get("jobs", []):
        job = by_id.get(job_id)
        if job and job.get("spec"):
            return {k: v for k, v in job["spec"].items()}
    return None
