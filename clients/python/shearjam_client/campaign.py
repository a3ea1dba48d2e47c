"""Campaign files: {"campaign", "defaults", "sweeps", "fits", "priority"} expanded into job specs.

A sweep is the cartesian product of its axes on top of "defaults":
- a list value is an axis: {"phi": [0.82, 0.84]};
- a range is an axis: {"linspace": [lo, hi, n]} (n values, ends included) or
  {"logspace": [lo, hi, n]} (n values spaced evenly in log between the values lo and hi, so
  [1e-5, 1e-3, 3] gives 1e-5, 1e-4, 1e-3); values are rounded to 12 significant digits so that
  0.1 + 0.2 style noise never makes a new job (the server's dedupe key sees exact doubles);
- "zip": {"phi": [...], "gamma_dot": [...]} is one axis whose fields move together (equal
  lengths; a list of such objects gives several zipped axes);
- any other value (a number, a string, an object such as "qs": {...}) is fixed.
A dotted key reaches into a nested object: "qs.dgamma": [1e-3, 1e-4] sets spec["qs"]["dgamma"];
objects are merged into what "defaults" set, so "qs.relax" in a sweep keeps the defaults' other
qs fields. Campaigns written before these extensions expand exactly as before.
"""
import copy
import itertools
import json
import math

from .errors import CampaignError

_RANGES = ("linspace", "logspace")


def load(path):
    """Reads and checks a campaign file; raises CampaignError naming the file and the field."""
    try:
        with open(path) as f:
            campaign = json.load(f)
    except OSError as e:
        raise CampaignError(f"cannot read {path}: {e.strerror}") from None
    except ValueError as e:
        raise CampaignError(f"{path} is not JSON: {e}") from None
    try:
        check(campaign)
    except CampaignError as e:
        raise CampaignError(f"{path}: {e}") from None
    return campaign


def check(campaign):
    if not isinstance(campaign, dict):
        raise CampaignError("a campaign is a JSON object")
    name = campaign.get("campaign")
    if not isinstance(name, str) or not name:
        raise CampaignError("is required (a non-empty string)", "campaign")
    if not isinstance(campaign.get("defaults", {}), dict):
        raise CampaignError("must be an object of spec fields", "defaults")
    sweeps = campaign.get("sweeps", [{}])
    if not isinstance(sweeps, list) or not all(isinstance(s, dict) for s in sweeps):
        raise CampaignError("must be a list of objects", "sweeps")
    if not isinstance(campaign.get("fits", []), list):
        raise CampaignError("must be a list of fit requests", "fits")
    p = campaign.get("priority")
    if p is not None and (isinstance(p, bool) or not isinstance(p, int)):
        raise CampaignError("must be an integer", "priority")


def expand(campaign):
    """The job specs of a campaign (dict), each labelled with its name, in sweep order."""
    check(campaign)
    name = campaign["campaign"]
    base = {}
    for key, value in campaign.get("defaults", {}).items():
        if is_range(value) or isinstance(value, list):
            raise CampaignError("defaults are single values; put axes in a sweep", f"defaults.{key}")
        set_field(base, key, value)
    specs = []
    for i, sweep in enumerate(campaign.get("sweeps", [{}])):
        fixed, axes = _axes(sweep, f"sweeps[{i}]")
        for combo in itertools.product(*[values for _, values in axes]):
            spec = copy.deepcopy(base)
            for key, value in fixed:
                set_field(spec, key, value)
            for (keys, _), values in zip(axes, combo):
                for key, value in zip(keys, values):
                    set_field(spec, key, value)
            spec["campaign"] = name
            specs.append(spec)
    return specs


def _axes(sweep, where):
    """Splits a sweep into fixed (key, value) pairs and axes ([keys], [tuple of values])."""
    fixed, axes = [], []
    for key, value in sweep.items():
        if key == "zip":
            groups = value if isinstance(value, list) else [value]
            for g, group in enumerate(groups):
                axes.append(_zip_axis(group, f"{where}.zip" + (f"[{g}]" if isinstance(value, list) else "")))
        elif is_range(value) or isinstance(value, list):
            axes.append(([key], [(v,) for v in values_of(value, f"{where}.{key}")]))
        else:
            fixed.append((key, value))
    return fixed, axes


def _zip_axis(group, where):
    if not isinstance(group, dict) or not group:
        raise CampaignError("must be an object of equal-length lists or ranges", where)
    keys, columns = [], []
    for key, value in group.items():
        if not (is_range(value) or isinstance(value, list)):
            raise CampaignError("must be a list or a range", f"{where}.{key}")
        keys.append(key)
        columns.append(values_of(value, f"{where}.{key}"))
    lengths = {len(c) for c in columns}
    if len(lengths) != 1:
        sizes = ", ".join(f"{k}: {len(c)}" for k, c in zip(keys, columns))
        raise CampaignError(f"zipped lists must have equal lengths ({sizes})", where)
    return keys, list(zip(*columns))


def is_range(value):
    return isinstance(value, dict) and len(value) == 1 and next(iter(value)) in _RANGES


def values_of(value, where):
    """The values of an axis: a list as given, or a range expanded."""
    if isinstance(value, list):
        if not value:
            raise CampaignError("an empty list gives no jobs", where)
        return list(value)
    kind, args = next(iter(value.items()))
    where = f"{where}.{kind}"
    if (not isinstance(args, list) or len(args) != 3
            or not all(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args)):
        raise CampaignError("must be [lo, hi, n]", where)
    lo, hi, n = args
    if n != int(n) or n < 1:
        raise CampaignError(f"n must be a positive integer (got {n})", where)
    n = int(n)
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise CampaignError("lo and hi must be finite", where)
    if n == 1 and lo != hi:
        raise CampaignError("n = 1 needs lo = hi", where)
    if kind == "linspace":
        vals = [lo + (hi - lo) * k / (n - 1) for k in range(n)] if n > 1 else [lo]
    else:
        if lo <= 0 or hi <= 0:
            raise CampaignError("logspace needs lo > 0 and hi > 0 (the values, not exponents)", where)
        a, b = math.log(lo), math.log(hi)
        vals = [math.exp(a + (b - a) * k / (n - 1)) for k in range(n)] if n > 1 else [lo]
    vals = [float(f"{v:.12g}") for v in vals]
    if all(isinstance(a, int) for a in (lo, hi)) and all(v == int(v) for v in vals):
        vals = [int(v) for v in vals]  # N: {"linspace": [64, 256, 4]} stays integer
    return vals


def set_field(spec, key, value):
    """Sets a possibly dotted key; objects merge into existing objects."""
    parts = key.split(".")
    if any(not p for p in parts):
        raise CampaignError("empty part in a dotted field name", key)
    node = spec
    for p in parts[:-1]:
        child = node.get(p)
        if child is None:
            child = node[p] = {}
        elif not isinstance(child, dict):
            raise CampaignError(f"{p} is not an object here", key)
        node = child
    last = parts[-1]
    if isinstance(value, dict) and isinstance(node.get(last), dict):
        for k, v in value.items():
            set_field(node[last], k, v)
    else:
        node[last] = copy.deepcopy(value)
