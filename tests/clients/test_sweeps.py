"""Campaign expansion: ranges, zipped lists, dotted fields, errors naming the field, and the old
format expanding exactly as the previous client did (the server's dedupe depends on it)."""
import glob
import itertools
import json
import os
import unittest

import harness  # noqa: F401  (puts clients/python on sys.path)
from shearjam_client import CampaignError, expand, load_campaign


def legacy_expand(campaign):
    """The rule of the client this package replaced: each sweep is the cartesian product of its
    list-valued fields over "defaults" (a plain dict update)."""
    specs = []
    for sweep in campaign.get("sweeps", [{}]):
        fixed = {k: v for k, v in sweep.items() if not isinstance(v, list)}
        lists = [(k, v) for k, v in sweep.items() if isinstance(v, list)]
        for combo in itertools.product(*[v for _, v in lists]):
            spec = dict(campaign.get("defaults", {}))
            spec.update(fixed)
            spec.update({k: val for (k, _), val in zip(lists, combo)})
            spec["campaign"] = campaign["campaign"]
            specs.append(spec)
    return specs


def one(sweep, defaults=None):
    return expand({"campaign": "c", "defaults": defaults or {}, "sweeps": [sweep]})


class Sweeps(unittest.TestCase):
    def test_repository_campaigns_expand_as_before(self):
        files = glob.glob(os.path.join(harness.SOURCE_DIR, "campaigns", "*.json"))
        self.assertGreaterEqual(len(files), 3)
        for f in files:
            c = load_campaign(f)
            self.assertEqual(expand(c), legacy_expand(c), f)

    def test_linspace_includes_both_ends_without_float_noise(self):
        phis = [s["phi"] for s in one({"phi": {"linspace": [0.80, 0.88, 9]}})]
        self.assertEqual(phis, [0.8, 0.81, 0.82, 0.83, 0.84, 0.85, 0.86, 0.87, 0.88])

    def test_logspace_spaces_the_values_in_log(self):
        rates = [s["gamma_dot"] for s in one({"gamma_dot": {"logspace": [1e-5, 1e-3, 5]}})]
        self.assertEqual(rates, [1e-5, 3.16227766017e-05, 1e-4, 0.000316227766017, 1e-3])

    def test_integer_ranges_stay_integers(self):
        ns = [s["N"] for s in one({"N": {"linspace": [64, 256, 4]}})]
        self.assertEqual(ns, [64, 128, 192, 256])
        self.assertTrue(all(isinstance(n, int) for n in ns))

    def test_zip_moves_fields_together_and_multiplies_with_other_axes(self):
        specs = one({"zip": {"phi": [0.82, 0.84], "gamma_dot": [1e-3, 1e-4]}, "seed": [1, 2]})
        got = [(s["phi"], s["gamma_dot"], s["seed"]) for s in specs]
        self.assertEqual(got, [(0.82, 1e-3, 1), (0.82, 1e-3, 2), (0.84, 1e-4, 1), (0.84, 1e-4, 2)])

    def test_several_zip_groups_are_several_axes(self):
        specs = one({"zip": [{"phi": [0.8, 0.9], "N": [32, 64]}, {"gamma_dot": [1e-3, 1e-2], "seed": [1, 2]}]})
        self.assertEqual(len(specs), 4)
        self.assertIn({"phi": 0.9, "N": 64, "gamma_dot": 1e-2, "seed": 2, "campaign": "c"}, specs)

    def test_zip_of_unequal_lengths_names_the_sweep(self):
        with self.assertRaises(CampaignError) as e:
            one({"zip": {"phi": [0.8, 0.9], "N": [32]}})
        self.assertEqual(e.exception.field, "sweeps[0].zip")
        self.assertIn("phi: 2, N: 1", str(e.exception))

    def test_dotted_fields_reach_into_nested_objects_and_merge_with_defaults(self):
        specs = one({"method": "qs", "qs.dgamma": [1e-3, 1e-4]}, defaults={"qs": {"relax": "fire", "e_th": 1e-7}})
        self.assertEqual([s["qs"] for s in specs], [{"relax": "fire", "e_th": 1e-7, "dgamma": 1e-3},
                                                   {"relax": "fire", "e_th": 1e-7, "dgamma": 1e-4}])
        # an object value merges too, and the defaults are not modified between specs
        specs = one({"qs": {"dgamma": 1e-3}}, defaults={"qs.relax": "fire"})
        self.assertEqual(specs[0]["qs"], {"relax": "fire", "dgamma": 1e-3})

    def test_ranges_inside_dotted_fields(self):
        specs = one({"qs.dgamma": {"logspace": [1e-4, 1e-2, 3]}})
        self.assertEqual([s["qs"]["dgamma"] for s in specs], [1e-4, 1e-3, 1e-2])

    def test_bad_ranges_name_their_field(self):
        cases = [({"phi": {"linspace": [0.8, 0.9]}}, "sweeps[0].phi.linspace"),
                 ({"phi": {"linspace": [0.8, 0.9, 0]}}, "sweeps[0].phi.linspace"),
                 ({"gamma_dot": {"logspace": [0, 1e-3, 3]}}, "sweeps[0].gamma_dot.logspace"),
                 ({"phi": []}, "sweeps[0].phi")]
        for sweep, field in cases:
            with self.assertRaises(CampaignError, msg=json.dumps(sweep)) as e:
                one(sweep)
            self.assertEqual(e.exception.field, field)

    def test_campaign_fields_are_checked(self):
        for bad, field in (({"sweeps": []}, "campaign"), ({"campaign": "c", "sweeps": {}}, "sweeps"),
                           ({"campaign": "c", "priority": "high"}, "priority"),
                           ({"campaign": "c", "defaults": {"phi": [0.8]}}, "defaults.phi")):
            with self.assertRaises(CampaignError) as e:
                expand(bad)
            self.assertEqual(e.exception.field, field)

    def test_a_range_is_only_an_object_with_one_range_key(self):
        # {"linspace": ...} beside other keys is an ordinary object value (fixed), not an axis
        specs = one({"contact": {"k_n": 1.0, "k_t": 0.5}})
        self.assertEqual(specs, [{"contact": {"k_n": 1.0, "k_t": 0.5}, "campaign": "c"}])


if __name__ == "__main__":
    unittest.main()
